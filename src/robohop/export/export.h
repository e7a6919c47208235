// Export of a map for other tools: GraphML (networkx, Gephi, igraph), a
// plain edge list (one edge a line), and NumPy's .npz (a zip of .npy arrays).
//
// Node ids are the map's NodeId values (0 .. N-1), the same ids `robohop
// plan --json` reports in "node". Edge weight is the planning weight of
// RoboHop Sec. III-D: intra-image edges 1, inter-image edges 0.
//
// Every writer is atomic (robohop::AtomicFile): it writes a partial file
// unique to the writer beside `path` and renames it over `path`, so an
// interrupted export never leaves a truncated file behind.
// I/O failures throw robohop::Error naming the file.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"

namespace robohop {

enum class ExportFormat {
  kGraphml,   // GraphML XML, undirected, typed node and edge attributes
  kEdgelist,  // text: "source target type weight similarity" per line
  kNpz,       // NumPy .npz: stored (uncompressed) zip of .npy arrays
};

// The names, once (core/fields.h): "graphml", "edgelist", "npz".
inline constexpr fields::EnumName<ExportFormat> kExportFormatNames[] = {
    {ExportFormat::kGraphml, "graphml"}, {ExportFormat::kEdgelist, "edgelist"}, {ExportFormat::kNpz, "npz"}};
constexpr std::span<const fields::EnumName<ExportFormat>> EnumNames(ExportFormat) { return kExportFormatNames; }

const char* ExportFormatName(ExportFormat format);  // "graphml" / "edgelist" / "npz"
// Parses "graphml", "edgelist" or "npz"; throws robohop::Error otherwise.
ExportFormat ParseExportFormat(const std::string& text);

// What an export is asked for beside the map and the file (`robohop
// export --format`): the format, or none (the output's extension says,
// ExportFormatFromPath).
struct ExportOptions {
  std::optional<ExportFormat> format;
  template <class V>
  void Describe(V& v) {
    v(format, {.name = "format", .doc = "the file's format (default: from the output's extension)"});
  }
  bool IsValid(std::string* error) const { return fields::CheckRanges(*this, error); }
};
// The format a file name implies: .graphml/.xml, .edgelist/.edges/.txt/.tsv,
// .npz; throws robohop::Error naming the path for any other extension.
ExportFormat ExportFormatFromPath(const std::string& path);

// Planning weight of an edge type (intra 1, inter and cross-session 0), as
// exported.
int ExportEdgeWeight(EdgeType type);

// GraphML with node attributes frame (int), segment (int), x, y (double,
// the pixel centroid in the map's frame size), area (long, pixels) and
// label ("f<frame>s<segment>"), and the node's stable key (issue 26):
// session (string, its session's id; "" for a map made in memory without
// session records), index (long, its index in the session) and
// session_index (int, the session's index in the map); edge attributes type
// ("intra"/"inter"/"cross-session"), weight (int), similarity (double, Eq. 1
// dot product, 0 for intra) and inliers (long, a cross-session edge's
// verified matches, else 0); graph attributes descriptor_name, frames,
// nodes, edges, sessions. Node element ids
// are the decimal NodeId values (networkx: read_graphml(p, node_type=int)).
// Edges in map.edges order. O(N + E).
void ExportGraphml(const TopologicalMap& map, const std::string& path);

// One edge a line, map.edges order, fields separated by one space:
//   source target type weight similarity
// e.g. "12 63 inter 0 0.9412"; type is intra, inter or cross-session. No
// header or comment lines; nodes without
// edges do not appear (use npz or graphml for node attributes). Reads back
// with networkx.read_edgelist(p, nodetype=int, data=[("type", str),
// ("weight", float), ("similarity", float)]). O(E).
void ExportEdgelist(const TopologicalMap& map, const std::string& path);

// A .npz (numpy.load) with these arrays, little-endian, C order:
//   nodes_frame (N,) uint32      nodes_segment (N,) uint32
//   nodes_xy (N, 2) float32      nodes_area (N,) int64
//   nodes_bbox (N, 4) int32 (x, y, width, height)
//   frames_size (F, 2) int32 (width, height)
//   descriptors (N, D) float32   clip (N, C) float32, only when present
//   edges (E, 2) uint32 (source, target; source < target)
//   edge_type (E,) uint8 (0 intra, 1 inter, 2 cross-session)
//   edge_weight (E,) float32     edge_similarity (E,) float32
//   edge_inliers (E,) uint32 (a cross-session edge's verified matches)
//   nodes_session (N,) uint32, nodes_index (N,) uint32: each node's stable
//     key (an index into session_ids, the index in that session)
//   frames_session (F,) uint32   session_ids (S,) <U32 (the sessions' ids)
// Uncompressed ("stored") entries with CRC-32; ZIP64 records are written
// when the file or an entry exceeds 4 GiB. O(file size), streaming: no copy
// of the descriptor matrix is made.
void ExportNpz(const TopologicalMap& map, const std::string& path);

// Dispatches on `format`.
void ExportMap(const TopologicalMap& map, ExportFormat format, const std::string& path);

}  // namespace robohop
