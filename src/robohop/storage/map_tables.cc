#include "robohop/storage/map_tables.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sqlite3.h>

#include "robohop/core/error.h"

namespace robohop::storage_internal {
namespace {

// A stored integer, called corrupt when outside [lo, hi].
std::int64_t Checked(const Database& db, std::int64_t v, std::int64_t lo, std::int64_t hi,
                     const std::string& what) {
  if (v < lo || v > hi) ThrowCorrupt(db, what + " is " + std::to_string(v) + ", out of range");
  return v;
}

// Rows are read in id order: a stored id other than `expected` means a gap.
void CheckNextId(const Database& db, std::int64_t stored, std::size_t expected,
                 const std::string& what, const char* kind) {
  if (stored != static_cast<std::int64_t>(expected))
    ThrowCorrupt(db, what + " is missing (next stored " + kind + " is " + std::to_string(stored) +
                         ")");
}

bool IsEmptyMask(const RleMask& m) { return m.height == 0 && m.width == 0 && m.counts.empty(); }

constexpr std::int64_t kMaxDescriptorDim = 1 << 16;  // as the metadata's (sqlite_map_store.cc)

std::string SessionName(const std::vector<Session>& sessions, std::size_t i) {
  return "session " + std::to_string(i) + (sessions[i].name.empty() ? "" : " ('" + sessions[i].name + "')");
}

// Inserts rows [first, end) with `head` ("INSERT INTO t(a, b) VALUES") and
// the row `row` ("(?,?)", `params` parameters), up to kInsertBatch rows a
// statement (as many as SQLite's limit on parameters allows; the rest one a
// statement): a statement's start and end cost about as much as a row, and
// within one statement SQLite's cursor stays on the table's last page, so
// rows in key order append without a search from the root (1M-node map,
// 64-d: 4.0 CPU s for its 4.7M edges one a statement, 1.6 s 64 a statement,
// 1.5 s 256). Rows keep their order. `bind(statement, base, i, slot)` binds
// row i's parameters base + 1 .. base + params; `slot` (< kInsertBatch) is
// its place in the statement, for a blob's scratch buffer that must live
// until the statement has run.
constexpr std::size_t kInsertBatch = 256;

template <class Bind>
void InsertRows(Database& db, const std::string& head, const std::string& row, int params, std::size_t first,
                std::size_t end, const std::string& context, Bind bind) {
  if (first >= end) return;
  const int max_params = sqlite3_limit(db.handle(), SQLITE_LIMIT_VARIABLE_NUMBER, -1);
  const std::size_t rows = std::max<std::size_t>(1, std::min<std::size_t>(kInsertBatch, max_params / params));
  std::string sql = head;
  for (std::size_t r = 0; r < rows; ++r) sql += (r == 0 ? "" : ",") + row;
  std::size_t i = first;
  if (rows > 1 && end - first >= rows) {
    Statement batch(db, sql.c_str(), context);
    for (; i + rows <= end; i += rows) {
      for (std::size_t r = 0; r < rows; ++r) bind(batch, static_cast<int>(r) * params, i + r, r);
      batch.Step();
      batch.Reset(/*clear_bindings=*/false);  // every parameter is bound again
    }
  }
  if (i == end) return;
  Statement one(db, (head + row).c_str(), context);
  for (; i < end; ++i) {
    bind(one, 0, i, 0);
    one.Step();
    one.Reset();
  }
}


// IEEE half precision, little-endian (a 'f16' row): `n` floats to halves
// (round to nearest even; beyond the half range they become infinities) and
// back (exact), by OpenCV's vectorized conversion.
const void* EncodeHalves(const float* data, std::size_t n, std::vector<std::uint16_t>& out) {
  out.resize(n);
  if (n == 0) return out.data();
  const cv::Mat in(1, static_cast<int>(n), CV_32F, const_cast<float*>(data));
  cv::Mat halves(1, static_cast<int>(n), CV_16F, out.data());
  in.convertTo(halves, CV_16F);
  if constexpr (std::endian::native == std::endian::big)
    for (auto& h : out) h = static_cast<std::uint16_t>((h >> 8) | (h << 8));
  return out.data();
}

void DecodeHalves(const void* bytes, std::size_t n, float* out, std::vector<std::uint16_t>& scratch) {
  if (n == 0) return;
  scratch.resize(n);
  std::memcpy(scratch.data(), bytes, n * 2);  // the blob may be unaligned
  if constexpr (std::endian::native == std::endian::big)
    for (auto& h : scratch) h = static_cast<std::uint16_t>((h >> 8) | (h << 8));
  const cv::Mat halves(1, static_cast<int>(n), CV_16F, scratch.data());
  cv::Mat floats(1, static_cast<int>(n), CV_32F, out);
  halves.convertTo(floats, CV_32F);
}

}  // namespace

const char* VectorDtypeName(VectorDtype dtype) { return dtype == VectorDtype::kF16 ? "f16" : "f32"; }

void ThrowCorrupt(const Database& db, const std::string& what) {
  throw Error(FileName(db.path()) + " is corrupt: " + what);
}

void ReadSessions(Database& db, TopologicalMap& map) {
  Statement s(db,
              "SELECT session, id, name, created, source, build_options_json, descriptor_name, descriptor_dim "
              "FROM sessions ORDER BY session",
              "reading sessions");
  while (s.Step()) {
    const std::size_t i = map.sessions.size();
    const std::string what = "session " + std::to_string(i);
    CheckNextId(db, s.ColumnInt(0), i, what, "session");
    Session r;
    r.id = s.ColumnText(1);
    r.name = s.ColumnText(2);
    r.created = s.ColumnText(3);
    r.source = s.ColumnText(4);
    r.build_options_json = s.ColumnText(5);
    r.descriptor_name = s.ColumnText(6);
    r.descriptor_dim = Checked(db, s.ColumnInt(7), 0, kMaxDescriptorDim, what + " descriptor_dim");
    map.sessions.push_back(std::move(r));
  }
}

std::string SessionRecordError(const std::vector<Session>& sessions, const std::string& descriptor_name,
                               std::int64_t descriptor_dim) {
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const Session& r = sessions[i];
    if (r.id.size() != 32 || r.id.find_first_not_of("0123456789abcdef") != std::string::npos)
      return SessionName(sessions, i) + " has id '" + r.id + "', not 32 lower-case hex digits";
    if (!r.build_options_json.empty() && !nlohmann::json::accept(r.build_options_json))
      return SessionName(sessions, i) + " has build options that are not valid JSON";
    if (r.descriptor_name != descriptor_name || r.descriptor_dim != descriptor_dim)
      return SessionName(sessions, i) + " has descriptors '" + r.descriptor_name + "' of dim " +
             std::to_string(r.descriptor_dim) + " but the map's are '" + descriptor_name + "' of dim " +
             std::to_string(descriptor_dim) + " (every session of a map has the map's descriptors)";
  }
  return "";
}

void WriteSessions(Database& db, const std::vector<Session>& sessions) {
  Statement s(db,
              "INSERT OR REPLACE INTO sessions(session, id, name, created, source, build_options_json, "
              "descriptor_name, descriptor_dim) VALUES(?,?,?,?,?,?,?,?)",
              "writing sessions");
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const Session& r = sessions[i];
    s.BindInt(1, static_cast<std::int64_t>(i));
    s.BindText(2, r.id);
    s.BindText(3, r.name);
    s.BindText(4, r.created);
    s.BindText(5, r.source);
    s.BindText(6, r.build_options_json);
    s.BindText(7, r.descriptor_name);
    s.BindInt(8, r.descriptor_dim);
    s.Step();
    s.Reset();
  }
}

void ReadStaleNodes(Database& db, TopologicalMap& map) {
  Statement s(db, "SELECT node_id, last_seen_session, stale_in_session FROM stale_nodes ORDER BY node_id",
              "reading stale nodes");
  while (s.Step()) {
    const std::string what = "stale mark " + std::to_string(map.stale_nodes.size());
    const auto node = Checked(db, s.ColumnInt(0), 0, UINT32_MAX - 1, what + " node");
    const auto last_seen = Checked(db, s.ColumnInt(1), 0, UINT32_MAX, what + " last_seen_session");
    const auto stale_in = Checked(db, s.ColumnInt(2), 0, UINT32_MAX, what + " stale_in_session");
    map.stale_nodes.push_back(StaleNode{NodeId(static_cast<std::uint32_t>(node)),
                                        static_cast<std::uint32_t>(last_seen),
                                        static_cast<std::uint32_t>(stale_in)});
  }
}

void WriteStaleNodes(Database& db, const TopologicalMap& map) {
  db.Execute("DELETE FROM stale_nodes", "writing stale nodes");
  Statement s(db, "INSERT INTO stale_nodes(node_id, last_seen_session, stale_in_session) VALUES(?,?,?)",
              "writing stale nodes");
  for (const StaleNode& m : map.stale_nodes) {
    s.BindInt(1, m.node.value);
    s.BindInt(2, m.last_seen_session);
    s.BindInt(3, m.stale_in_session);
    s.Step();
    s.Reset();
  }
}

void ReadFrames(Database& db, TopologicalMap& map, const InputLimits& limits, bool with_session) {
  const char* sql = with_session
                        ? "SELECT frame_id, source_path, width, height, session FROM frames ORDER BY frame_id"
                        : "SELECT frame_id, source_path, width, height, 0 FROM frames ORDER BY frame_id";
  Statement s(db, sql, "reading frames");
  while (s.Step()) {
    const std::size_t i = map.frames.size();
    const std::string what = "frame " + std::to_string(i);
    CheckNextId(db, s.ColumnInt(0), i, what, "frame");
    const auto width = Checked(db, s.ColumnInt(2), 1, limits.max_mask_side, what + " width");
    const auto height = Checked(db, s.ColumnInt(3), 1, limits.max_mask_side, what + " height");
    if (width * height > limits.max_mask_pixels)
      ThrowCorrupt(db, what + " is " + std::to_string(width) + "x" + std::to_string(height) +
                           ", more than the limit of " + std::to_string(limits.max_mask_pixels) +
                           " pixels (InputLimits.max_mask_pixels)");
    const std::int64_t session = s.ColumnInt(4);
    if (session < 0 || session >= static_cast<std::int64_t>(map.NumSessions()))
      ThrowCorrupt(db, what + " belongs to session " + std::to_string(session) + " but the file has " +
                           std::to_string(map.NumSessions()) + " sessions");
    map.frames.push_back({FrameId(static_cast<std::uint32_t>(i)), s.ColumnText(1), int(width),
                          int(height), static_cast<std::uint32_t>(session)});
  }
}

void ReadSegments(Database& db, TopologicalMap& map, const InputLimits& limits, bool masks) {
  const std::string sql =
      std::string("SELECT node_id, frame_id, segment_index, x, y, bbox_x, bbox_y, bbox_w, bbox_h, "
                  "area, centroid_x, centroid_y, predicted_iou, stability_score, mask_height, "
                  "mask_width, ") +
      (masks ? "rle" : "NULL") + " FROM segments ORDER BY node_id";
  Statement s(db, sql.c_str(), "reading segments");
  while (s.Step()) {
    const std::size_t i = map.nodes.size();
    const std::string what = "node " + std::to_string(i);
    CheckNextId(db, s.ColumnInt(0), i, what, "node");
    const std::int64_t frame = s.ColumnInt(1);
    if (frame < 0 || frame >= static_cast<std::int64_t>(map.NumFrames()))
      ThrowCorrupt(db, what + " refers to frame " + std::to_string(frame) + " but the map has " +
                           std::to_string(map.NumFrames()) + " frames");
    const auto index = Checked(db, s.ColumnInt(2), 0, UINT32_MAX, what + " segment index");
    const Node node{NodeId(static_cast<std::uint32_t>(i)), FrameId(static_cast<std::uint32_t>(frame)),
                    static_cast<std::uint32_t>(index), float(s.ColumnReal(3)),
                    float(s.ColumnReal(4))};
    Segment seg;
    int box[4];
    for (int k = 0; k < 4; ++k)
      box[k] = int(Checked(db, s.ColumnInt(5 + k), INT32_MIN, INT32_MAX, what + " bbox"));
    seg.bbox = {box[0], box[1], box[2], box[3]};
    seg.area = s.ColumnInt(9);
    seg.centroid_x = float(s.ColumnReal(10));
    seg.centroid_y = float(s.ColumnReal(11));
    seg.predicted_iou = float(s.ColumnReal(12));
    seg.stability_score = float(s.ColumnReal(13));
    seg.mask.height = int(Checked(db, s.ColumnInt(14), 0, INT32_MAX, what + " mask height"));
    seg.mask.width = int(Checked(db, s.ColumnInt(15), 0, INT32_MAX, what + " mask width"));
    if (!masks) {  // geometry only
      seg.mask = RleMask{};
      map.nodes.push_back(node);
      map.segments.push_back(std::move(seg));
      continue;
    }
    std::size_t bytes = 0;
    const void* rle = s.ColumnBlob(16, &bytes);
    if (bytes % 4 != 0)
      ThrowCorrupt(db, what + " has an RLE blob of " + std::to_string(bytes) + " bytes");
    const Frame& f = map.frames[static_cast<std::size_t>(frame)];
    const bool empty = seg.mask.height == 0 && seg.mask.width == 0 && bytes == 0;
    if (!empty && (seg.mask.height != f.height || seg.mask.width != f.width))
      ThrowCorrupt(db, "the mask of " + what + " is " + std::to_string(seg.mask.width) + "x" +
                           std::to_string(seg.mask.height) + " (width x height) but its frame " +
                           std::to_string(frame) + " is " + std::to_string(f.width) + "x" +
                           std::to_string(f.height));
    // At most one run per pixel and the leading zero run.
    if (bytes / 4 > static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height) + 1)
      ThrowCorrupt(db, what + " has " + std::to_string(bytes / 4) + " RLE runs, more than its " +
                           std::to_string(f.width) + "x" + std::to_string(f.height) + " pixels");
    seg.mask.counts.resize(bytes / 4);
    DecodeLittleEndian(rle, bytes / 4, seg.mask.counts.data());
    if (!empty)
      ValidateRle(seg.mask, FileName(db.path()) + " is corrupt: the mask of " + what, limits);
    map.nodes.push_back(node);
    map.segments.push_back(std::move(seg));
  }
}

Matrix ReadVectors(Database& db, const std::string& table, std::int64_t dim, std::size_t rows) {
  const std::int64_t file_bytes = db.QueryInt("PRAGMA page_count", "reading " + table) *
                                  db.QueryInt("PRAGMA page_size", "reading " + table);
  // Each row holds at least dim x 2 bytes ('f16'); the floats allocated are
  // at most twice the file's size. dim <= 2^16 and rows < 2^32 (node ids):
  // the product fits in 64 bits.
  if (static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(dim) * 2 >
      static_cast<std::uint64_t>(file_bytes))
    ThrowCorrupt(db, table + " would need " + std::to_string(rows) + " x " + std::to_string(dim) +
                         " values, more than the file's " + std::to_string(file_bytes) + " bytes");
  Matrix m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(dim));
  const std::string sql = "SELECT node_id, dtype, dim, data FROM " + table + " ORDER BY node_id";
  Statement s(db, sql.c_str(), "reading " + table);
  std::vector<std::uint16_t> scratch;
  std::size_t i = 0;
  for (; s.Step(); ++i) {
    const std::string what = "the " + table + " row of node " + std::to_string(i);
    if (i >= rows) ThrowCorrupt(db, table + " has more rows than the " + std::to_string(rows) + " nodes");
    if (s.ColumnInt(0) != static_cast<std::int64_t>(i)) ThrowCorrupt(db, what + " is missing");
    const std::string dtype = s.ColumnText(1);
    if (dtype != "f32" && dtype != "f16")
      ThrowCorrupt(db, what + " has dtype '" + dtype + "', not 'f32' or 'f16'");
    if (s.ColumnInt(2) != dim)
      ThrowCorrupt(db, what + " has dim " + std::to_string(s.ColumnInt(2)) +
                           " but the map's is " + std::to_string(dim));
    const std::int64_t width = dtype == "f16" ? 2 : 4;
    std::size_t bytes = 0;
    const void* data = s.ColumnBlob(3, &bytes);
    if (bytes != static_cast<std::size_t>(dim * width))
      ThrowCorrupt(db, what + " has a blob of " + std::to_string(bytes) + " bytes, expected dim * " +
                           std::to_string(width) + " = " + std::to_string(dim * width) + " ('" + dtype + "')");
    if (width == 2)
      DecodeHalves(data, static_cast<std::size_t>(dim), m.data() + i * dim, scratch);
    else
      DecodeLittleEndian(data, static_cast<std::size_t>(dim), m.data() + i * dim);
  }
  if (i != rows)
    ThrowCorrupt(db, table + " has " + std::to_string(i) + " rows for " + std::to_string(rows) +
                         " nodes");
  return m;
}

void ReadEdges(Database& db, TopologicalMap& map, bool with_inliers) {
  const char* sql = with_inliers ? "SELECT source, target, type, similarity, inliers FROM edges ORDER BY rowid"
                                 : "SELECT source, target, type, similarity, 0 FROM edges ORDER BY rowid";
  Statement s(db, sql, "reading edges");
  while (s.Step()) {
    const std::string what = "edge " + std::to_string(map.edges.size());
    const auto source = Checked(db, s.ColumnInt(0), 0, UINT32_MAX - 1, what + " source");
    const auto target = Checked(db, s.ColumnInt(1), 0, UINT32_MAX - 1, what + " target");
    const auto type = Checked(db, s.ColumnInt(2), 0, with_inliers ? 2 : 1, what + " type");
    const auto inliers = Checked(db, s.ColumnInt(4), 0, UINT32_MAX, what + " inliers");
    map.edges.push_back(Edge{NodeId(static_cast<std::uint32_t>(source)),
                             NodeId(static_cast<std::uint32_t>(target)), static_cast<EdgeType>(type),
                             float(s.ColumnReal(3)), static_cast<std::uint32_t>(inliers)});
  }
}

void WriteFrames(Database& db, const TopologicalMap& map, std::size_t first_frame) {
  InsertRows(db, "INSERT INTO frames(frame_id, source_path, width, height, session) VALUES", "(?,?,?,?,?)", 5,
             first_frame, map.NumFrames(), "writing frames", [&](Statement& s, int b, std::size_t i, std::size_t) {
               s.BindInt(b + 1, static_cast<std::int64_t>(i));
               s.BindText(b + 2, map.frames[i].source_path);
               s.BindInt(b + 3, map.frames[i].width);
               s.BindInt(b + 4, map.frames[i].height);
               s.BindInt(b + 5, map.frames[i].session);
             });
}

void WriteSegments(Database& db, const TopologicalMap& map, std::size_t first_node) {
  // The message naming the node is built only for a mask that breaks a rule.
  for (std::size_t i = first_node; i < map.NumNodes(); ++i) {
    const RleMask& mask = map.segments[i].mask;
    if (IsEmptyMask(mask)) continue;
    try {
      ValidateRle(mask, "");
    } catch (const Error&) {
      ValidateRle(mask, "cannot save to " + FileName(db.path()) + ": the mask of node " + std::to_string(i));
    }
  }
  std::vector<std::vector<std::uint32_t>> scratch(kInsertBatch);
  InsertRows(db,
             "INSERT INTO segments(node_id, frame_id, segment_index, x, y, bbox_x, bbox_y, "
             "bbox_w, bbox_h, area, centroid_x, centroid_y, predicted_iou, stability_score, "
             "mask_height, mask_width, rle) VALUES",
             "(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", 17, first_node, map.NumNodes(), "writing segments",
             [&](Statement& s, int b, std::size_t i, std::size_t slot) {
               const Node& n = map.nodes[i];
               const Segment& seg = map.segments[i];
               s.BindInt(b + 1, static_cast<std::int64_t>(i));
               s.BindInt(b + 2, n.frame.value);
               s.BindInt(b + 3, n.segment_index);
               s.BindReal(b + 4, n.x);
               s.BindReal(b + 5, n.y);
               const std::int64_t ints[] = {seg.bbox.x, seg.bbox.y, seg.bbox.width, seg.bbox.height, seg.area};
               for (int k = 0; k < 5; ++k) s.BindInt(b + 6 + k, ints[k]);
               const float reals[] = {seg.centroid_x, seg.centroid_y, seg.predicted_iou, seg.stability_score};
               for (int k = 0; k < 4; ++k) s.BindReal(b + 11 + k, reals[k]);
               s.BindInt(b + 15, seg.mask.height);
               s.BindInt(b + 16, seg.mask.width);
               const auto& counts = seg.mask.counts;
               s.BindBlob(b + 17, EncodeLittleEndian(counts.data(), counts.size(), scratch[slot]), counts.size() * 4);
             });
}

void WriteVectors(Database& db, const std::string& table, const Matrix& m, std::size_t first_node,
                  VectorDtype dtype) {
  const auto dim = static_cast<std::size_t>(m.cols());
  const bool half = dtype == VectorDtype::kF16;
  std::vector<std::vector<float>> scratch(half ? 0 : kInsertBatch);
  std::vector<std::vector<std::uint16_t>> halves(half ? kInsertBatch : 0);
  const std::string row = std::string("(?,'") + VectorDtypeName(dtype) + "',?,?)";
  InsertRows(db, "INSERT INTO " + table + "(node_id, dtype, dim, data) VALUES", row, 3, first_node,
             static_cast<std::size_t>(m.rows()), "writing " + table,
             [&](Statement& s, int b, std::size_t i, std::size_t slot) {
               s.BindInt(b + 1, static_cast<std::int64_t>(i));
               s.BindInt(b + 2, static_cast<std::int64_t>(dim));
               if (half)
                 s.BindBlob(b + 3, EncodeHalves(m.data() + i * dim, dim, halves[slot]), dim * 2);
               else
                 s.BindBlob(b + 3, EncodeLittleEndian(m.data() + i * dim, dim, scratch[slot]), dim * 4);
             });
}

void WriteEdges(Database& db, const TopologicalMap& map) {
  // The table's CHECK(type IN (0, 1, 2)) is enforced here (the caller
  // disables SQLite's check: it builds a temporary table for the IN list on
  // every row, most of the time of writing millions of edges).
  for (std::size_t i = 0; i < map.edges.size(); ++i) {
    const auto type = static_cast<int>(map.edges[i].type);
    if (type < 0 || type > 2)
      throw Error("cannot save to " + FileName(db.path()) + ": edge " + std::to_string(i) + " has type " +
                  std::to_string(type) + ", not 0 (intra), 1 (inter) or 2 (cross-session)");
  }
  // Stored edges are skipped by the primary key (their similarity is kept);
  // rows keep their order (their rowids: the load order).
  InsertRows(db, "INSERT OR IGNORE INTO edges(source, target, type, similarity, inliers) VALUES", "(?,?,?,?,?)", 5,
             0, map.edges.size(), "writing edges", [&](Statement& s, int b, std::size_t i, std::size_t) {
               const Edge& e = map.edges[i];
               s.BindInt(b + 1, e.source.value);
               s.BindInt(b + 2, e.target.value);
               s.BindInt(b + 3, static_cast<int>(e.type));
               s.BindReal(b + 4, e.similarity);
               s.BindInt(b + 5, e.inliers);
             });
}

void ReadKeypoints(Database& db, TopologicalMap& map) {
  Statement s(db, "SELECT frame_id, count, descriptor_bytes, xy, segment, descriptors FROM keypoints ORDER BY frame_id",
              "reading keypoints");
  std::vector<FrameKeypoints> out;
  std::vector<std::uint32_t> segments;
  while (s.Step()) {
    const std::size_t f = out.size();
    const std::string what = "the keypoints of frame " + std::to_string(f);
    if (f >= map.NumFrames()) ThrowCorrupt(db, "keypoints has more rows than the " + std::to_string(map.NumFrames()) + " frames");
    CheckNextId(db, s.ColumnInt(0), f, what, "frame");
    // The blobs' sizes are checked against the count before anything is
    // allocated for them.
    const auto count = static_cast<std::size_t>(Checked(db, s.ColumnInt(1), 0, 1000000, what + " count"));
    const auto bytes = static_cast<int>(Checked(db, s.ColumnInt(2), 0, 128, what + " descriptor_bytes"));
    std::size_t xy_size = 0, segment_size = 0, descriptor_size = 0;
    const void* xy = s.ColumnBlob(3, &xy_size);
    const void* segment = s.ColumnBlob(4, &segment_size);
    const void* descriptors = s.ColumnBlob(5, &descriptor_size);
    if (xy_size != count * 8 || segment_size != count * 4 || descriptor_size != count * bytes)
      ThrowCorrupt(db, what + " hold blobs of " + std::to_string(xy_size) + ", " + std::to_string(segment_size) +
                           " and " + std::to_string(descriptor_size) + " bytes for " + std::to_string(count) +
                           " keypoints of " + std::to_string(bytes) + " bytes");
    FrameKeypoints k;
    k.descriptor_bytes = count > 0 ? bytes : 0;
    std::vector<float> interleaved(2 * count);
    if (count > 0) DecodeLittleEndian(xy, 2 * count, interleaved.data());
    k.x.resize(count);
    k.y.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      k.x[i] = interleaved[2 * i];
      k.y[i] = interleaved[2 * i + 1];
    }
    segments.resize(count);
    if (count > 0) DecodeLittleEndian(segment, count, segments.data());
    k.segment.assign(segments.begin(), segments.end());  // two's complement: 0xFFFFFFFF is -1
    const auto* d = static_cast<const std::uint8_t*>(descriptors);
    if (descriptor_size > 0) k.descriptors.assign(d, d + descriptor_size);
    out.push_back(std::move(k));
  }
  if (!out.empty() && out.size() != map.NumFrames())
    ThrowCorrupt(db, "keypoints has " + std::to_string(out.size()) + " rows for " + std::to_string(map.NumFrames()) +
                         " frames");
  map.keypoints = std::move(out);
}

void WriteKeypoints(Database& db, const TopologicalMap& map, std::size_t first_frame) {
  if (map.keypoints.empty()) return;
  Statement s(db,
              "INSERT INTO keypoints(frame_id, count, descriptor_bytes, xy, segment, descriptors) "
              "VALUES(?,?,?,?,?,?)",
              "writing keypoints");
  std::vector<float> xy, xy_scratch;
  std::vector<std::uint32_t> segment, segment_scratch;
  for (std::size_t f = first_frame; f < map.keypoints.size(); ++f) {
    const FrameKeypoints& k = map.keypoints[f];
    const std::size_t n = k.size();
    xy.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      xy[2 * i] = k.x[i];
      xy[2 * i + 1] = k.y[i];
    }
    segment.assign(k.segment.begin(), k.segment.end());
    s.BindInt(1, static_cast<std::int64_t>(f));
    s.BindInt(2, static_cast<std::int64_t>(n));
    s.BindInt(3, k.descriptor_bytes);
    s.BindBlob(4, EncodeLittleEndian(xy.data(), xy.size(), xy_scratch), xy.size() * 4);
    s.BindBlob(5, EncodeLittleEndian(segment.data(), n, segment_scratch), n * 4);
    s.BindBlob(6, k.descriptors.data(), k.descriptors.size());
    s.Step();
    s.Reset();
  }
}

}  // namespace robohop::storage_internal
