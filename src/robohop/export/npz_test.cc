// The npz export read back by a zip reader written here from the zip
// specification (APPNOTE 6.3: end records, central directory, local headers,
// ZIP64 extra fields), and by numpy/networkx when /usr/bin/python3 has them.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robohop/export/export.h"
#include "robohop/export/zip_writer.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

TopologicalMap SmallMap() {
  TopologicalMap map;
  map.descriptor_name = "small";
  for (std::uint32_t f = 0; f < 2; ++f) {
    map.frames.push_back({FrameId(f), "", 64 + int(f), 48});
    for (std::uint32_t k = 0; k < 3; ++k) {
      Node n;
      n.id = NodeId(static_cast<std::uint32_t>(map.nodes.size()));
      n.frame = FrameId(f);
      n.segment_index = k;
      n.x = 1.5f * n.id.value;
      n.y = 40.f - n.id.value;
      map.nodes.push_back(n);
      Segment s;
      s.area = 11 * (n.id.value + 1);
      s.bbox = {int(k), int(f), 3, 4};
      map.segments.push_back(s);
    }
  }
  map.descriptors.resize(6, 5);
  for (int i = 0; i < map.descriptors.size(); ++i) map.descriptors.data()[i] = 0.25f * i - 2.f;
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra),
               MakeEdge(NodeId(1), NodeId(2), EdgeType::kIntra),
               MakeEdge(NodeId(3), NodeId(5), EdgeType::kIntra),
               MakeEdge(NodeId(0), NodeId(3), EdgeType::kInter, 0.9375f),
               MakeEdge(NodeId(2), NodeId(5), EdgeType::kInter, 0.9921875f)};
  return map;
}

std::uint64_t Le(const std::string& s, std::size_t at, int bytes) {
  if (at + bytes > s.size()) throw std::runtime_error("read past the end of the zip");
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

struct NpyArray {
  std::string descr;
  std::string shape;  // as written, e.g. "(6, 5)"
  std::string data;
};

// Reads every entry of a stored zip; fails the test on a bad CRC, a
// compressed entry, or inconsistent headers.
std::map<std::string, NpyArray> ReadNpz(const std::string& path, bool* saw_zip64) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string z = ss.str();
  const std::size_t eocd = z.rfind(std::string("PK\x05\x06", 4));
  EXPECT_NE(eocd, std::string::npos);
  EXPECT_EQ(eocd + 22, z.size());  // no comment
  std::uint64_t count = Le(z, eocd + 10, 2), cd_size = Le(z, eocd + 12, 4),
                cd_offset = Le(z, eocd + 16, 4);
  *saw_zip64 = false;
  if (count == 0xFFFF || cd_size == 0xFFFFFFFF || cd_offset == 0xFFFFFFFF) {
    *saw_zip64 = true;
    const std::size_t locator = eocd - 20;
    EXPECT_EQ(Le(z, locator, 4), 0x07064b50u);
    const std::size_t record = Le(z, locator + 8, 8);
    EXPECT_EQ(Le(z, record, 4), 0x06064b50u);
    count = Le(z, record + 32, 8);
    cd_size = Le(z, record + 40, 8);
    cd_offset = Le(z, record + 48, 8);
    EXPECT_EQ(record, cd_offset + cd_size);
  } else {
    EXPECT_EQ(eocd, cd_offset + cd_size);
  }
  std::map<std::string, NpyArray> arrays;
  std::size_t p = cd_offset;
  for (std::uint64_t i = 0; i < count; ++i) {
    EXPECT_EQ(Le(z, p, 4), 0x02014b50u);
    EXPECT_EQ(Le(z, p + 10, 2), 0u) << "method must be stored";
    const auto crc = static_cast<std::uint32_t>(Le(z, p + 16, 4));
    std::uint64_t csize = Le(z, p + 20, 4), usize = Le(z, p + 24, 4);
    const std::size_t name_len = Le(z, p + 28, 2), extra_len = Le(z, p + 30, 2),
                      comment_len = Le(z, p + 32, 2);
    std::uint64_t offset = Le(z, p + 42, 4);
    const std::string name = z.substr(p + 46, name_len);
    // ZIP64 extended information: the fields that are 0xFFFFFFFF, in order.
    for (std::size_t x = p + 46 + name_len; x < p + 46 + name_len + extra_len;) {
      const auto id = Le(z, x, 2), len = Le(z, x + 2, 2);
      if (id == 0x0001) {
        *saw_zip64 = true;
        std::size_t f = x + 4;
        if (usize == 0xFFFFFFFF) { usize = Le(z, f, 8); f += 8; }
        if (csize == 0xFFFFFFFF) { csize = Le(z, f, 8); f += 8; }
        if (offset == 0xFFFFFFFF) { offset = Le(z, f, 8); f += 8; }
        EXPECT_EQ(f, x + 4 + len);
      }
      x += 4 + len;
    }
    EXPECT_EQ(csize, usize);
    p += 46 + name_len + extra_len + comment_len;
    // Local header.
    EXPECT_EQ(Le(z, offset, 4), 0x04034b50u) << name;
    EXPECT_EQ(static_cast<std::uint32_t>(Le(z, offset + 14, 4)), crc) << name;
    const std::size_t lname = Le(z, offset + 26, 2), lextra = Le(z, offset + 28, 2);
    EXPECT_EQ(z.substr(offset + 30, lname), name);
    // A local ZIP64 extended information field holds both sizes (4.5.3).
    for (std::size_t x = offset + 30 + lname; x < offset + 30 + lname + lextra;) {
      const auto id = Le(z, x, 2), len = Le(z, x + 2, 2);
      if (id == 0x0001) {
        *saw_zip64 = true;
        EXPECT_EQ(len, 16u) << name;
        EXPECT_EQ(Le(z, x + 4, 8), usize) << name;
        EXPECT_EQ(Le(z, x + 12, 8), csize) << name;
      }
      x += 4 + len;
    }
    const std::string data = z.substr(offset + 30 + lname + lextra, usize);
    EXPECT_EQ(data.size(), usize) << name;
    EXPECT_EQ(internal::Crc32(data.data(), data.size()), crc) << name;
    // .npy payload.
    EXPECT_EQ(data.substr(0, 6), "\x93NUMPY") << name;
    const std::size_t header_len = Le(data, 8, 2);
    EXPECT_EQ((10 + header_len) % 64, 0u) << name;
    const std::string header = data.substr(10, header_len);
    NpyArray a;
    const auto d = header.find("'descr': '") + 10;
    a.descr = header.substr(d, header.find('\'', d) - d);
    const auto s = header.find("'shape': ") + 9;
    a.shape = header.substr(s, header.find(')', s) - s + 1);
    EXPECT_NE(header.find("'fortran_order': False"), std::string::npos);
    a.data = data.substr(10 + header_len);
    EXPECT_TRUE(name.size() > 4 && name.substr(name.size() - 4) == ".npy") << name;
    arrays[name.substr(0, name.size() - 4)] = a;
  }
  EXPECT_EQ(p, cd_offset + cd_size);
  return arrays;
}

template <class T>
std::vector<T> As(const NpyArray& a) {
  std::vector<T> v(a.data.size() / sizeof(T));
  EXPECT_EQ(v.size() * sizeof(T), a.data.size());
  std::memcpy(v.data(), a.data.data(), a.data.size());
  return v;
}

void CheckArrays(const TopologicalMap& map, const std::map<std::string, NpyArray>& arrays) {
  for (const char* name : {"nodes_frame", "nodes_segment", "nodes_xy", "nodes_area", "nodes_bbox",
                           "frames_size", "descriptors", "edges", "edge_type", "edge_weight",
                           "edge_similarity"})
    ASSERT_TRUE(arrays.count(name)) << name;
  EXPECT_EQ(arrays.count("clip"), map.clip ? 1u : 0u);
  const auto& A = arrays;
  EXPECT_EQ(A.at("nodes_frame").descr, "<u4");
  EXPECT_EQ(A.at("nodes_frame").shape, "(6,)");
  EXPECT_EQ(A.at("nodes_xy").shape, "(6, 2)");
  EXPECT_EQ(A.at("descriptors").shape, "(6, 5)");
  EXPECT_EQ(A.at("edges").shape, "(5, 2)");
  EXPECT_EQ(A.at("edge_type").descr, "|u1");
  const auto frame = As<std::uint32_t>(A.at("nodes_frame"));
  const auto segment = As<std::uint32_t>(A.at("nodes_segment"));
  const auto xy = As<float>(A.at("nodes_xy"));
  const auto area = As<std::int64_t>(A.at("nodes_area"));
  const auto bbox = As<std::int32_t>(A.at("nodes_bbox"));
  for (std::size_t i = 0; i < map.NumNodes(); ++i) {
    EXPECT_EQ(frame[i], map.nodes[i].frame.value);
    EXPECT_EQ(segment[i], map.nodes[i].segment_index);
    EXPECT_EQ(xy[2 * i], map.nodes[i].x);
    EXPECT_EQ(xy[2 * i + 1], map.nodes[i].y);
    EXPECT_EQ(area[i], map.segments[i].area);
    EXPECT_EQ(bbox[4 * i], map.segments[i].bbox.x);
    EXPECT_EQ(bbox[4 * i + 3], map.segments[i].bbox.height);
  }
  const auto sizes = As<std::int32_t>(A.at("frames_size"));
  EXPECT_EQ(sizes, (std::vector<std::int32_t>{64, 48, 65, 48}));
  const auto desc = As<float>(A.at("descriptors"));
  for (int i = 0; i < map.descriptors.size(); ++i) EXPECT_EQ(desc[i], map.descriptors.data()[i]);
  const auto ends = As<std::uint32_t>(A.at("edges"));
  const auto type = As<std::uint8_t>(A.at("edge_type"));
  const auto weight = As<float>(A.at("edge_weight"));
  const auto sim = As<float>(A.at("edge_similarity"));
  for (std::size_t i = 0; i < map.edges.size(); ++i) {
    EXPECT_EQ(ends[2 * i], map.edges[i].source.value);
    EXPECT_EQ(ends[2 * i + 1], map.edges[i].target.value);
    EXPECT_EQ(type[i], static_cast<std::uint8_t>(map.edges[i].type));  // 0 intra, 1 inter, 2 cross-session
    EXPECT_EQ(weight[i], map.edges[i].type == EdgeType::kIntra ? 1.f : 0.f);
    EXPECT_EQ(sim[i], map.edges[i].similarity);
  }
}

TEST(ExportNpz, ZipStructureCrcsAndArrays) {
  testing::TempDir tmp;
  const TopologicalMap map = SmallMap();
  ExportNpz(map, tmp.File("m.npz"));
  bool zip64 = true;
  const auto arrays = ReadNpz(tmp.File("m.npz"), &zip64);
  EXPECT_FALSE(zip64);  // small files need no ZIP64 records
  CheckArrays(map, arrays);
}

TEST(ExportNpz, Zip64RecordsReadBack) {
  testing::TempDir tmp;
  TopologicalMap map = SmallMap();
  map.clip = Matrix::Constant(6, 3, 0.5f);
  // ZIP64 local headers (libzip writes central-directory and end records
  // in ZIP64 form only past 4 GiB of sizes or offsets).
  internal::WriteNpz(map, tmp.File("m64.npz"), /*force_zip64=*/true);
  bool zip64 = false;
  const auto arrays = ReadNpz(tmp.File("m64.npz"), &zip64);
  EXPECT_TRUE(zip64);
  CheckArrays(map, arrays);
  EXPECT_EQ(arrays.at("clip").shape, "(6, 3)");
}

TEST(ExportNpz, EmptyMap) {
  testing::TempDir tmp;
  TopologicalMap map;
  map.descriptors.resize(0, 8);
  ExportNpz(map, tmp.File("e.npz"));
  bool zip64 = true;
  const auto arrays = ReadNpz(tmp.File("e.npz"), &zip64);
  EXPECT_EQ(arrays.at("descriptors").shape, "(0, 8)");
  EXPECT_EQ(arrays.at("edges").shape, "(0, 2)");
}

// Issue 26: the node keys, frame sessions, session ids and inliers.
TEST(ExportNpz, NodeKeysSessionsAndInliers) {
  testing::TempDir tmp;
  TopologicalMap map = SmallMap();
  map.frames[1].session = 1;
  map.edges[3].type = EdgeType::kCrossSession;  // 0-3
  map.edges[3].inliers = 21;
  map.edges[4].type = EdgeType::kCrossSession;  // 2-5
  map.sessions = {Session{.id = "0123456789abcdef0123456789abcdef"}, Session{.id = "ffffffffffffffffffffffffffffff01"}};
  map.Validate();
  ExportNpz(map, tmp.File("m.npz"));
  bool zip64 = true;
  const auto arrays = ReadNpz(tmp.File("m.npz"), &zip64);
  CheckArrays(map, arrays);  // the existing arrays as they were
  EXPECT_EQ(As<std::uint32_t>(arrays.at("nodes_session")), (std::vector<std::uint32_t>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(As<std::uint32_t>(arrays.at("nodes_index")), (std::vector<std::uint32_t>{0, 1, 2, 0, 1, 2}));
  EXPECT_EQ(As<std::uint32_t>(arrays.at("frames_session")), (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(As<std::uint32_t>(arrays.at("edge_inliers")), (std::vector<std::uint32_t>{0, 0, 0, 21, 0}));
  EXPECT_EQ(As<std::uint8_t>(arrays.at("edge_type"))[3], 2);
  const NpyArray& ids = arrays.at("session_ids");
  EXPECT_EQ(ids.descr, "<U32");
  EXPECT_EQ(ids.shape, "(2,)");
  const auto units = As<std::uint32_t>(ids);
  ASSERT_EQ(units.size(), 64u);
  std::string second;
  for (std::size_t c = 32; c < 64; ++c) second += static_cast<char>(units[c]);
  EXPECT_EQ(second, "ffffffffffffffffffffffffffffff01");
}

// numpy.load, zipfile.testzip and networkx's readers on the three exports.
TEST(ExportPython, NumpyAndNetworkxReadTheExports) {
  const char* python = "/usr/bin/python3";
  if (std::system("/usr/bin/python3 -c 'import numpy, networkx' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << python << " lacks numpy or networkx (apt install python3-numpy python3-networkx)";
  testing::TempDir tmp;
  TopologicalMap map = SmallMap();
  internal::WriteNpz(map, tmp.File("m.npz"), false);
  internal::WriteNpz(map, tmp.File("m64.npz"), true);
  ExportGraphml(map, tmp.File("m.graphml"));
  ExportEdgelist(map, tmp.File("m.edgelist"));
  const std::string script = tmp.File("check.py");
  std::ofstream(script) << R"(import json, sys, zipfile, numpy as np, networkx as nx
d = sys.argv[1]
out = {}
for name in ("m.npz", "m64.npz"):
    assert zipfile.ZipFile(d + "/" + name).testzip() is None  # CRCs
    z = np.load(d + "/" + name)
    out[name] = {k: {"dtype": str(z[k].dtype), "shape": list(z[k].shape),
                     "values": z[k].ravel().tolist()} for k in z.files}
g = nx.read_graphml(d + "/m.graphml", node_type=int)
out["graphml"] = {"nodes": g.number_of_nodes(), "edges": g.number_of_edges(),
                  "node4": g.nodes[4], "edge25": g.edges[2, 5],
                  "plan": nx.dijkstra_path(g, 0, 5, weight="weight")}
e = nx.read_edgelist(d + "/m.edgelist", nodetype=int,
                     data=[("type", str), ("weight", float), ("similarity", float)])
out["edgelist"] = {"edges": e.number_of_edges(), "edge03": e.edges[0, 3]}
print(json.dumps(out))
)";
  FILE* pipe = popen((std::string(python) + " " + script + " " + tmp.path().string()).c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) text.append(buf, n);
  ASSERT_EQ(pclose(pipe), 0) << text;
  const auto j = nlohmann::json::parse(text);
  for (const char* name : {"m.npz", "m64.npz"}) {
    const auto& z = j[name];
    EXPECT_EQ(z["nodes_frame"]["dtype"], "uint32");
    EXPECT_EQ(z["nodes_frame"]["values"], (std::vector<int>{0, 0, 0, 1, 1, 1}));
    EXPECT_EQ(z["nodes_area"]["dtype"], "int64");
    EXPECT_EQ(z["nodes_area"]["values"][5], map.segments[5].area);
    EXPECT_EQ(z["descriptors"]["shape"], (std::vector<int>{6, 5}));
    EXPECT_EQ(z["descriptors"]["values"][29].get<float>(), map.descriptors(5, 4));
    EXPECT_EQ(z["edges"]["values"], (std::vector<int>{0, 1, 1, 2, 3, 5, 0, 3, 2, 5}));
    EXPECT_EQ(z["edge_type"]["values"], (std::vector<int>{0, 0, 0, 1, 1}));
    EXPECT_EQ(z["edge_weight"]["values"], (std::vector<double>{1, 1, 1, 0, 0}));
  }
  const auto& g = j["graphml"];
  EXPECT_EQ(g["nodes"], 6);
  EXPECT_EQ(g["edges"], 5);
  EXPECT_EQ(g["node4"]["frame"], 1);
  EXPECT_EQ(g["node4"]["segment"], 1);
  EXPECT_EQ(g["node4"]["area"], 55);
  EXPECT_EQ(g["edge25"]["type"], "inter");
  EXPECT_EQ(g["edge25"]["weight"], 0);
  // 0 -> 3 (inter, free) -> 5 (one intra hop) costs 1; 0 -> 1 -> 2 -> 5
  // costs 2: with the exported weights networkx takes the first.
  EXPECT_EQ(g["plan"], (std::vector<int>{0, 3, 5}));
  EXPECT_EQ(j["edgelist"]["edges"], 5);
  EXPECT_EQ(j["edgelist"]["edge03"]["type"], "inter");
  EXPECT_EQ(j["edgelist"]["edge03"]["weight"], 0.0);
}

}  // namespace
}  // namespace robohop
