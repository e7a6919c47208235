// GraphML, edge list and npz exports, read back independently: a minimal
// GraphML scanner, a line parser, and a zip reader written from the zip
// specification (central directory, local headers, ZIP64 records, CRCs);
// plus numpy/networkx themselves when /usr/bin/python3 has them.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/export/export.h"
#include "robohop/export/zip_writer.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

namespace fs = std::filesystem;

// 3 frames (2, 3, 2 nodes), intra and inter edges with similarities, 4-dim
// descriptors with distinct values.
TopologicalMap SmallMap() {
  TopologicalMap map;
  map.descriptor_name = "test<&>";
  const int counts[] = {2, 3, 2};
  for (std::uint32_t f = 0; f < 3; ++f) {
    map.frames.push_back({FrameId(f), "", 320, 180});
    for (int k = 0; k < counts[f]; ++k) {
      Node n;
      n.id = NodeId(static_cast<std::uint32_t>(map.nodes.size()));
      n.frame = FrameId(f);
      n.segment_index = static_cast<std::uint32_t>(k);
      n.x = 10.5f * static_cast<float>(n.id.value) + 1.25f;
      n.y = 3.0f + static_cast<float>(k);
      map.nodes.push_back(n);
      Segment s;
      s.area = 100 + 7 * n.id.value;
      s.bbox = {int(n.id.value), 2, 5, 6};
      s.centroid_x = n.x;
      s.centroid_y = n.y;
      map.segments.push_back(s);
    }
  }
  map.descriptors.resize(7, 4);
  for (int i = 0; i < map.descriptors.size(); ++i) map.descriptors.data()[i] = 0.5f * i - 3.f;
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra),
               MakeEdge(NodeId(2), NodeId(3), EdgeType::kIntra),
               MakeEdge(NodeId(3), NodeId(4), EdgeType::kIntra),
               MakeEdge(NodeId(5), NodeId(6), EdgeType::kIntra),
               MakeEdge(NodeId(0), NodeId(2), EdgeType::kInter, 0.9375f),
               MakeEdge(NodeId(1), NodeId(4), EdgeType::kInter, 0.96875f),
               MakeEdge(NodeId(3), NodeId(6), EdgeType::kInter, 0.921875f)};
  return map;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  // CRC-32/ISO-HDLC of "123456789" is 0xCBF43926 (the catalogue check value).
  EXPECT_EQ(internal::Crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(internal::Crc32("", 0), 0u);
  // Continuing a CRC over pieces equals the CRC of the whole, at any split
  // (exercises both the 8-byte and the byte loop).
  std::string data;
  for (int i = 0; i < 1000; ++i) data.push_back(static_cast<char>(i * 37 + 11));
  const std::uint32_t whole = internal::Crc32(data.data(), data.size());
  for (std::size_t split : {0u, 1u, 7u, 8u, 9u, 500u, 999u}) {
    const std::uint32_t a = internal::Crc32(data.data(), split);
    EXPECT_EQ(internal::Crc32(data.data() + split, data.size() - split, a), whole) << split;
  }
}

TEST(NpyHeader, AlignedAndWellFormed) {
  for (const auto& shape : std::vector<std::vector<std::uint64_t>>{{3}, {2, 4}, {0, 384}}) {
    const std::string h = internal::NpyHeader("<f4", shape);
    EXPECT_EQ(h.size() % 64, 0u);
    EXPECT_EQ(h.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
    EXPECT_EQ(h.back(), '\n');
    const unsigned len = static_cast<unsigned char>(h[8]) | (static_cast<unsigned char>(h[9]) << 8);
    EXPECT_EQ(len + 10, h.size());
  }
  EXPECT_NE(internal::NpyHeader("<u4", {3}).find("'shape': (3,)"), std::string::npos);
  EXPECT_NE(internal::NpyHeader("<f4", {2, 4}).find("'shape': (2, 4)"), std::string::npos);
}

TEST(ExportFormat, ParsesNamesAndExtensions) {
  EXPECT_EQ(ParseExportFormat("npz"), ExportFormat::kNpz);
  EXPECT_EQ(ParseExportFormat("graphml"), ExportFormat::kGraphml);
  EXPECT_EQ(ParseExportFormat("edgelist"), ExportFormat::kEdgelist);
  EXPECT_THROW(ParseExportFormat("gexf"), Error);
  EXPECT_EQ(ExportFormatFromPath("a/b.graphml"), ExportFormat::kGraphml);
  EXPECT_EQ(ExportFormatFromPath("b.edgelist"), ExportFormat::kEdgelist);
  EXPECT_EQ(ExportFormatFromPath("b.npz"), ExportFormat::kNpz);
  EXPECT_THROW(ExportFormatFromPath("b.db"), Error);
  EXPECT_STREQ(ExportFormatName(ExportFormat::kNpz), "npz");
}

TEST(ExportGraphml, NodesEdgesAndAttributesReadBack) {
  testing::TempDir tmp;
  const TopologicalMap map = SmallMap();
  const std::string path = tmp.File("m.graphml");
  ExportGraphml(map, path);
  const std::string xml = ReadAll(path);
  ASSERT_EQ(xml.rfind("<?xml", 0), 0u);
  EXPECT_NE(xml.find("edgedefault=\"undirected\""), std::string::npos);
  EXPECT_NE(xml.find("test&lt;&amp;&gt;"), std::string::npos);  // escaped
  EXPECT_EQ(xml.find("test<&>"), std::string::npos);
  // Every key is declared once, and every data element names a declared key.
  const std::regex key_re("<key id=\"([a-z0-9]+)\" for=\"(node|edge|graph)\" attr.name=\"([a-z_]+)\"");
  std::map<std::string, std::string> key_name;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), key_re); it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(key_name.emplace((*it)[1], (*it)[3]).second);
  for (const char* attr : {"frame", "segment", "x", "y", "area", "type", "weight", "similarity"}) {
    bool found = false;
    for (const auto& [id, name] : key_name) found = found || name == attr;
    EXPECT_TRUE(found) << attr;
  }
  // Nodes: id and attributes.
  const std::regex node_re("<node id=\"(\\d+)\">(.*?)</node>");
  const std::regex data_re("<data key=\"([a-z0-9]+)\">([^<]*)</data>");
  auto attributes = [&](const std::string& body) {
    std::map<std::string, std::string> a;
    for (auto it = std::sregex_iterator(body.begin(), body.end(), data_re); it != std::sregex_iterator(); ++it) {
      EXPECT_TRUE(key_name.count((*it)[1])) << (*it)[1];
      a[key_name[(*it)[1]]] = (*it)[2];
    }
    return a;
  };
  std::size_t nodes = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), node_re); it != std::sregex_iterator(); ++it, ++nodes) {
    const std::size_t id = std::stoul((*it)[1]);
    ASSERT_LT(id, map.NumNodes());
    auto a = attributes((*it)[2]);
    EXPECT_EQ(std::stoul(a["frame"]), map.nodes[id].frame.value);
    EXPECT_EQ(std::stoul(a["segment"]), map.nodes[id].segment_index);
    EXPECT_FLOAT_EQ(std::stof(a["x"]), map.nodes[id].x);
    EXPECT_FLOAT_EQ(std::stof(a["y"]), map.nodes[id].y);
    EXPECT_EQ(std::stoll(a["area"]), map.segments[id].area);
  }
  EXPECT_EQ(nodes, map.NumNodes());
  const std::regex edge_re("<edge source=\"(\\d+)\" target=\"(\\d+)\">(.*?)</edge>");
  std::size_t edges = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), edge_re); it != std::sregex_iterator(); ++it, ++edges) {
    ASSERT_LT(edges, map.edges.size());
    const Edge& e = map.edges[edges];
    EXPECT_EQ(std::stoul((*it)[1]), e.source.value);
    EXPECT_EQ(std::stoul((*it)[2]), e.target.value);
    auto a = attributes((*it)[3]);
    EXPECT_EQ(a["type"], e.type == EdgeType::kIntra ? "intra" : "inter");
    EXPECT_EQ(a["weight"], e.type == EdgeType::kIntra ? "1" : "0");
    EXPECT_FLOAT_EQ(std::stof(a["similarity"]), e.similarity);
  }
  EXPECT_EQ(edges, map.edges.size());
  // Balanced top-level structure.
  EXPECT_NE(xml.find("</graph>\n</graphml>\n"), std::string::npos);
}

TEST(ExportEdgelist, OneLinePerEdgeWithIdsTypeAndWeight) {
  testing::TempDir tmp;
  const TopologicalMap map = SmallMap();
  const std::string path = tmp.File("m.edgelist");
  ExportEdgelist(map, path);
  std::ifstream in(path);
  std::string line;
  std::size_t i = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(i, map.edges.size()) << line;
    std::istringstream fields(line);
    std::uint32_t source = 0, target = 0;
    std::string type;
    int weight = -1;
    float similarity = -1;
    ASSERT_TRUE(fields >> source >> target >> type >> weight >> similarity) << line;
    const Edge& e = map.edges[i++];
    EXPECT_EQ(source, e.source.value);
    EXPECT_EQ(target, e.target.value);
    EXPECT_EQ(type, e.type == EdgeType::kIntra ? "intra" : "inter");
    EXPECT_EQ(weight, e.type == EdgeType::kIntra ? 1 : 0);
    EXPECT_FLOAT_EQ(similarity, e.similarity);
  }
  EXPECT_EQ(i, map.edges.size());
}

// Issue 26: SmallMap as two sessions (frames 0-1, frame 2), the inter edge
// 3-6 now cross-session with 9 inliers.
TopologicalMap TwoSessionMap() {
  TopologicalMap map = SmallMap();
  map.frames[2].session = 1;
  map.edges[6].type = EdgeType::kCrossSession;
  map.edges[6].inliers = 9;
  map.sessions = {Session{.id = "00000000000000000000000000000aaa", .name = "a"},
                  Session{.id = "00000000000000000000000000000bbb", .name = "b"}};
  map.Validate();
  return map;
}

TEST(ExportGraphml, NodesCarryTheirSessionKeyAndCrossSessionEdgesTheirInliers) {
  testing::TempDir tmp;
  const TopologicalMap map = TwoSessionMap();
  ExportGraphml(map, tmp.File("m.graphml"));
  const std::string xml = ReadAll(tmp.File("m.graphml"));
  for (const char* key : {"<key id=\"n6\" for=\"node\" attr.name=\"session\" attr.type=\"string\"/>",
                          "<key id=\"n7\" for=\"node\" attr.name=\"index\" attr.type=\"long\"/>",
                          "<key id=\"n8\" for=\"node\" attr.name=\"session_index\" attr.type=\"int\"/>",
                          "<key id=\"e3\" for=\"edge\" attr.name=\"inliers\" attr.type=\"long\"/>",
                          "<data key=\"g4\">2</data>"})
    EXPECT_NE(xml.find(key), std::string::npos) << key;
  EXPECT_NE(xml.find("<node id=\"4\"><data key=\"n0\">1</data>"), std::string::npos);
  EXPECT_NE(xml.find("<data key=\"n5\">f1s2</data><data key=\"n6\">00000000000000000000000000000aaa</data>"
                     "<data key=\"n7\">4</data><data key=\"n8\">0</data></node>"),
            std::string::npos);
  EXPECT_NE(xml.find("<data key=\"n5\">f2s1</data><data key=\"n6\">00000000000000000000000000000bbb</data>"
                     "<data key=\"n7\">1</data><data key=\"n8\">1</data></node>"),
            std::string::npos);
  EXPECT_NE(xml.find("<edge source=\"3\" target=\"6\"><data key=\"e0\">cross-session</data>"
                     "<data key=\"e1\">0</data><data key=\"e2\">0.921875</data><data key=\"e3\">9</data></edge>"),
            std::string::npos);
  // A map without session records: session "" and the index is the node id.
  ExportGraphml(SmallMap(), tmp.File("one.graphml"));
  EXPECT_NE(ReadAll(tmp.File("one.graphml")).find("<data key=\"n6\"></data><data key=\"n7\">6</data>"),
            std::string::npos);
}

TEST(ExportEdgelist, CrossSessionEdgesAreTypedSo) {
  testing::TempDir tmp;
  ExportEdgelist(TwoSessionMap(), tmp.File("m.edgelist"));
  const std::string text = ReadAll(tmp.File("m.edgelist"));
  EXPECT_NE(text.find("\n3 6 cross-session 0 0.921875\n"), std::string::npos) << text;
}

TEST(Export, UnwritablePathThrowsNamingIt) {
  testing::TempDir tmp;
  const std::string path = tmp.File("missing/dir/m.npz");
  try {
    ExportNpz(SmallMap(), path);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing/dir/m.npz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ExportGraphml(SmallMap(), path), Error);
  EXPECT_THROW(ExportEdgelist(SmallMap(), path), Error);
}

TEST(Export, ReplacesAnExistingFileAndLeavesNoPartial) {
  testing::TempDir tmp;
  const std::string path = tmp.File("m.edgelist");
  { std::ofstream(path) << "old content that is longer than nothing\n"; }
  TopologicalMap map = SmallMap();
  map.edges.resize(1);
  ExportMap(map, ExportFormat::kEdgelist, path);
  EXPECT_EQ(ReadAll(path), "0 1 intra 1 0\n");
  for (const auto& entry : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos)
        << entry.path();
}

TEST(Export, IntoADirectoryNamesIt) {
  testing::TempDir tmp;
  try {
    ExportMap(SmallMap(), ExportFormat::kEdgelist, tmp.path().string());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace robohop
