// ExportNpz: the map's nodes (with their session keys), descriptors and
// edges as .npy arrays in a stored zip (written by libzip through ZipWriter).
#include <cstdint>
#include <utility>
#include <vector>

#include "robohop/export/export.h"
#include "robohop/export/zip_writer.h"

namespace robohop {
namespace internal {
namespace {

// Adds "<name>.npy": the header, then `data` (already in C order; valid
// until zip->Finish()).
void AddArray(ZipWriter* zip, const std::string& name, const std::string& descr,
              const std::vector<std::uint64_t>& shape, ZipWriter::Piece data) {
  zip->Add(name + ".npy", {zip->Keep(NpyHeader(descr, shape)), data});
}

// Adds an array built here, kept by `zip` until it is written.
template <class T>
void AddArray(ZipWriter* zip, const std::string& name, const std::string& descr,
              const std::vector<std::uint64_t>& shape, std::vector<T> data) {
  AddArray(zip, name, descr, shape, zip->Keep(std::move(data)));
}

void AddMatrix(ZipWriter* zip, const std::string& name, const Matrix& m) {
  AddArray(zip, name, "<f4",
           {static_cast<std::uint64_t>(m.rows()), static_cast<std::uint64_t>(m.cols())},
           {m.data(), static_cast<std::size_t>(m.size()) * sizeof(float)});
}

}  // namespace

void WriteNpz(const TopologicalMap& map, const std::string& path, bool force_zip64) {
  const std::size_t n = map.NumNodes();
  const std::size_t e = map.edges.size();
  AtomicFile file(path);
  ZipWriter zip(&file, force_zip64);
  {
    std::vector<std::uint32_t> frame(n), segment(n);
    std::vector<float> xy(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      frame[i] = map.nodes[i].frame.value;
      segment[i] = map.nodes[i].segment_index;
      xy[2 * i] = map.nodes[i].x;
      xy[2 * i + 1] = map.nodes[i].y;
    }
    AddArray(&zip, "nodes_frame", "<u4", {n}, std::move(frame));
    AddArray(&zip, "nodes_segment", "<u4", {n}, std::move(segment));
    AddArray(&zip, "nodes_xy", "<f4", {n, 2}, std::move(xy));
  }
  {
    std::vector<std::int64_t> area(n, 0);
    std::vector<std::int32_t> bbox(4 * n, 0);
    for (std::size_t i = 0; i < n && i < map.segments.size(); ++i) {
      const Segment& s = map.segments[i];
      area[i] = s.area;
      bbox[4 * i] = s.bbox.x;
      bbox[4 * i + 1] = s.bbox.y;
      bbox[4 * i + 2] = s.bbox.width;
      bbox[4 * i + 3] = s.bbox.height;
    }
    AddArray(&zip, "nodes_area", "<i8", {n}, std::move(area));
    AddArray(&zip, "nodes_bbox", "<i4", {n, 4}, std::move(bbox));
  }
  {
    std::vector<std::int32_t> size(2 * map.NumFrames());
    for (std::size_t f = 0; f < map.NumFrames(); ++f) {
      size[2 * f] = map.frames[f].width;
      size[2 * f + 1] = map.frames[f].height;
    }
    AddArray(&zip, "frames_size", "<i4", {map.NumFrames(), 2}, std::move(size));
  }
  {
    // Issue 26: each node's stable key (its session, nodes_session, an index
    // into session_ids; its index in that session, nodes_index), each
    // frame's session, and the sessions' ids ("" for a map made in memory
    // without session records) as 32-character unicode strings.
    const std::size_t sessions = map.NumSessions();
    std::vector<std::uint32_t> session(n), index(n), frame_session(map.NumFrames());
    std::vector<std::uint32_t> ids(32 * sessions, 0);  // <U32: UTF-32 code units, zero-padded
    for (std::uint32_t s = 0; s < sessions; ++s) {
      const auto [first, last] = map.SessionNodes(s);
      for (std::uint32_t i = first.value; i < last.value; ++i) {
        session[i] = s;
        index[i] = i - first.value;
      }
      const std::string& id = map.SessionId(s);
      for (std::size_t c = 0; c < id.size() && c < 32; ++c) ids[32 * s + c] = static_cast<unsigned char>(id[c]);
    }
    for (std::size_t f = 0; f < map.NumFrames(); ++f) frame_session[f] = map.frames[f].session;
    AddArray(&zip, "nodes_session", "<u4", {n}, std::move(session));
    AddArray(&zip, "nodes_index", "<u4", {n}, std::move(index));
    AddArray(&zip, "frames_session", "<u4", {map.NumFrames()}, std::move(frame_session));
    AddArray(&zip, "session_ids", "<U32", {sessions}, std::move(ids));
  }
  AddMatrix(&zip, "descriptors", map.descriptors);
  if (map.clip) AddMatrix(&zip, "clip", *map.clip);
  {
    std::vector<std::uint32_t> ends(2 * e);
    std::vector<std::uint8_t> type(e);
    std::vector<float> weight(e), similarity(e);
    std::vector<std::uint32_t> inliers(e);
    for (std::size_t i = 0; i < e; ++i) {
      const Edge& edge = map.edges[i];
      ends[2 * i] = edge.source.value;
      ends[2 * i + 1] = edge.target.value;
      type[i] = static_cast<std::uint8_t>(edge.type);
      weight[i] = static_cast<float>(ExportEdgeWeight(edge.type));
      similarity[i] = edge.similarity;
      inliers[i] = edge.inliers;
    }
    AddArray(&zip, "edges", "<u4", {e, 2}, std::move(ends));
    AddArray(&zip, "edge_type", "|u1", {e}, std::move(type));
    AddArray(&zip, "edge_weight", "<f4", {e}, std::move(weight));
    AddArray(&zip, "edge_similarity", "<f4", {e}, std::move(similarity));
    AddArray(&zip, "edge_inliers", "<u4", {e}, std::move(inliers));
  }
  zip.Finish();
  file.Commit();
}

}  // namespace internal

void ExportNpz(const TopologicalMap& map, const std::string& path) {
  internal::WriteNpz(map, path, /*force_zip64=*/false);
}

}  // namespace robohop
