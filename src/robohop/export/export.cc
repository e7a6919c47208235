// ExportGraphml, ExportEdgelist and the format helpers.
#include "robohop/export/export.h"

#include <filesystem>
#include <vector>

#include <fmt/format.h>

#include "robohop/core/error.h"
#include "robohop/export/zip_writer.h"

namespace robohop {
namespace {

// Buffers formatted text and flushes it to the file in large writes.
class TextOut {
 public:
  explicit TextOut(AtomicFile* file) : file_(file) {}
  template <class... Args>
  void Print(fmt::format_string<Args...> f, Args&&... args) {
    fmt::format_to(std::back_inserter(buffer_), f, std::forward<Args>(args)...);
    if (buffer_.size() > (1 << 20)) Flush();
  }
  void Flush() {
    file_->Write(buffer_.data(), buffer_.size());
    buffer_.clear();
  }

 private:
  AtomicFile* file_;
  fmt::memory_buffer buffer_;
};

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

const char* ExportFormatName(ExportFormat format) { return fields::NameOf(format); }

ExportFormat ParseExportFormat(const std::string& text) {
  for (const auto& n : EnumNames(ExportFormat{}))
    if (text == n.name) return n.value;
  throw Error("--format '" + text + "': expected " + fields::ChoicesText(fields::EnumChoices<ExportFormat>().c_str()));
}

ExportFormat ExportFormatFromPath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".graphml" || ext == ".xml") return ExportFormat::kGraphml;
  if (ext == ".edgelist" || ext == ".edges" || ext == ".txt" || ext == ".tsv")
    return ExportFormat::kEdgelist;
  if (ext == ".npz") return ExportFormat::kNpz;
  throw Error("'" + path + "': cannot tell the export format from the extension '" + ext +
              "' (use .graphml, .edgelist or .npz, or give --format)");
}

int ExportEdgeWeight(EdgeType type) { return type == EdgeType::kIntra ? 1 : 0; }

void ExportGraphml(const TopologicalMap& map, const std::string& path) {
  AtomicFile file(path);
  TextOut out(&file);
  out.Print(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\" "
      "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
      "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n");
  struct Key { const char* id; const char* domain; const char* name; const char* type; };
  static constexpr Key kKeys[] = {
      {"g0", "graph", "descriptor_name", "string"}, {"g1", "graph", "frames", "long"},
      {"g2", "graph", "nodes", "long"},             {"g3", "graph", "edges", "long"},
      {"n0", "node", "frame", "int"},               {"n1", "node", "segment", "int"},
      {"n2", "node", "x", "double"},                {"n3", "node", "y", "double"},
      {"n4", "node", "area", "long"},               {"n5", "node", "label", "string"},
      {"e0", "edge", "type", "string"},             {"e1", "edge", "weight", "int"},
      {"e2", "edge", "similarity", "double"},
      // Issue 26: the node's stable key (session id, index in the session),
      // its session's index, the verified matches of a cross-session edge.
      {"g4", "graph", "sessions", "long"},          {"n6", "node", "session", "string"},
      {"n7", "node", "index", "long"},              {"n8", "node", "session_index", "int"},
      {"e3", "edge", "inliers", "long"},
  };
  for (const Key& k : kKeys)
    out.Print("  <key id=\"{}\" for=\"{}\" attr.name=\"{}\" attr.type=\"{}\"/>\n", k.id, k.domain,
              k.name, k.type);
  out.Print("  <graph id=\"robohop\" edgedefault=\"undirected\">\n");
  out.Print("    <data key=\"g0\">{}</data>\n", XmlEscape(map.descriptor_name));
  out.Print("    <data key=\"g1\">{}</data>\n    <data key=\"g2\">{}</data>\n"
            "    <data key=\"g3\">{}</data>\n",
            map.NumFrames(), map.NumNodes(), map.edges.size());
  out.Print("    <data key=\"g4\">{}</data>\n", map.NumSessions());
  std::vector<std::string> session_ids;  // escaped once
  for (std::uint32_t s = 0; s < map.NumSessions(); ++s) session_ids.push_back(XmlEscape(map.SessionId(s)));
  for (std::uint32_t s = 0; s < map.NumSessions(); ++s) {
    const auto [first, last] = map.SessionNodes(s);
    for (std::uint32_t i = first.value; i < last.value; ++i) {
      const Node& n = map.nodes[i];
      const std::int64_t area = i < map.segments.size() ? map.segments[i].area : 0;
      out.Print(
          "    <node id=\"{}\"><data key=\"n0\">{}</data><data key=\"n1\">{}</data>"
          "<data key=\"n2\">{}</data><data key=\"n3\">{}</data><data key=\"n4\">{}</data>"
          "<data key=\"n5\">f{}s{}</data><data key=\"n6\">{}</data><data key=\"n7\">{}</data>"
          "<data key=\"n8\">{}</data></node>\n",
          n.id.value, n.frame.value, n.segment_index, n.x, n.y, area, n.frame.value,
          n.segment_index, session_ids[s], i - first.value, s);
    }
  }
  for (const Edge& e : map.edges) {
    out.Print(
        "    <edge source=\"{}\" target=\"{}\"><data key=\"e0\">{}</data>"
        "<data key=\"e1\">{}</data><data key=\"e2\">{}</data><data key=\"e3\">{}</data></edge>\n",
        e.source.value, e.target.value, EdgeTypeName(e.type), ExportEdgeWeight(e.type),
        e.similarity, e.inliers);
  }
  out.Print("  </graph>\n</graphml>\n");
  out.Flush();
  file.Commit();
}

void ExportEdgelist(const TopologicalMap& map, const std::string& path) {
  AtomicFile file(path);
  TextOut out(&file);
  for (const Edge& e : map.edges)
    out.Print("{} {} {} {} {}\n", e.source.value, e.target.value, EdgeTypeName(e.type),
              ExportEdgeWeight(e.type), e.similarity);
  out.Flush();
  file.Commit();
}

void ExportMap(const TopologicalMap& map, ExportFormat format, const std::string& path) {
  switch (format) {
    case ExportFormat::kGraphml: ExportGraphml(map, path); return;
    case ExportFormat::kEdgelist: ExportEdgelist(map, path); return;
    case ExportFormat::kNpz: ExportNpz(map, path); return;
  }
}

}  // namespace robohop
