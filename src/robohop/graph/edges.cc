#include "robohop/graph/edges.h"

#include <algorithm>
#include <limits>
#include <string>

#include "robohop/core/error.h"
#include "robohop/graph/dot_kernel.h"

namespace robohop {
namespace {

// Eq. 1 from the ka rows at `a` to the kb rows at `b` (row-major, d columns
// each): s = a b^T in `buffer` (grown, never shrunk), one edge per row of `a`
// to its argmax (lowest column on ties) when above `threshold` or
// `associate_all`.
void Associate(const float* a, std::ptrdiff_t ka, std::uint32_t a_first, const float* b,
               std::ptrdiff_t kb, std::uint32_t b_first, std::ptrdiff_t d, float threshold,
               bool fallback, bool associate_all, std::vector<float>* buffer,
               std::vector<Edge>* out) {
  if (ka == 0 || kb == 0) return;
  if (buffer->size() < static_cast<std::size_t>(ka * kb)) buffer->resize(ka * kb);
  float* s = buffer->data();
  internal::DotProducts(a, ka, b, kb, d, s);
  const std::size_t before = out->size();
  float best = -std::numeric_limits<float>::infinity();
  std::ptrdiff_t best_i = 0, best_j = 0;
  for (std::ptrdiff_t i = 0; i < ka; ++i) {
    const float* row = s + i * kb;
    std::ptrdiff_t j = 0;
    for (std::ptrdiff_t k = 1; k < kb; ++k)
      if (row[k] > row[j]) j = k;
    if (associate_all || row[j] > threshold)
      out->push_back(MakeEdge(NodeId(a_first + static_cast<std::uint32_t>(i)),
                              NodeId(b_first + static_cast<std::uint32_t>(j)), EdgeType::kInter,
                              row[j]));
    if (row[j] > best) best = row[j], best_i = i, best_j = j;
  }
  if (fallback && out->size() == before)
    out->push_back(MakeEdge(NodeId(a_first + static_cast<std::uint32_t>(best_i)),
                            NodeId(b_first + static_cast<std::uint32_t>(best_j)),
                            EdgeType::kInter, best));
}

// Inter edges of one frame pair (t, t') for `options.association`: the
// Eq. 1 edges, the keypoint links, or their union / intersection; then the
// fallback (the best descriptor pair) when none is left.
void AssociatePair(const TopologicalMap& map, const std::vector<std::uint32_t>& offsets, std::int64_t t,
                   std::int64_t tp, const GraphOptions& options, const keypoints::KeypointOptions& kp_options,
                   bool fallback, std::vector<float>* buffer, std::vector<Edge>* out) {
  const Matrix& h = map.descriptors;
  const std::ptrdiff_t d = h.cols();
  const std::uint32_t a_first = offsets[t], b_first = offsets[tp];
  const std::ptrdiff_t ka = offsets[t + 1] - a_first, kb = offsets[tp + 1] - b_first;
  if (options.association == Association::kDescriptor) {
    Associate(h.data() + a_first * d, ka, a_first, h.data() + b_first * d, kb, b_first, d,
              options.inter_threshold, fallback && options.fallback_edge, options.associate_all, buffer, out);
    return;
  }
  std::vector<Edge> descriptor_edges;
  if (options.association != Association::kKeypoints)
    Associate(h.data() + a_first * d, ka, a_first, h.data() + b_first * d, kb, b_first, d, options.inter_threshold,
              /*fallback=*/false, options.associate_all, buffer, &descriptor_edges);
  const FrameKeypoints& fa = map.keypoints[t];
  const FrameKeypoints& fb = map.keypoints[tp];
  const std::vector<keypoints::SegmentLink> links =
      keypoints::LinkSegments(fa, fb, keypoints::MatchFrames(fa, fb, kp_options), kp_options);
  std::vector<Edge> pair;
  auto link_edge = [&](const keypoints::SegmentLink& l) {
    const NodeId i(a_first + static_cast<std::uint32_t>(l.a)), j(b_first + static_cast<std::uint32_t>(l.b));
    return MakeEdge(i, j, EdgeType::kInter, h.row(i.value).dot(h.row(j.value)));
  };
  if (options.association == Association::kKeypoints || options.association == Association::kEither)
    for (const keypoints::SegmentLink& l : links) pair.push_back(link_edge(l));
  if (options.association == Association::kEither) {
    pair.insert(pair.end(), descriptor_edges.begin(), descriptor_edges.end());
  } else if (options.association == Association::kBoth) {
    for (const Edge& e : descriptor_edges) {
      // Eq. 1 edges run from frame t (the lower ids) to t'.
      const NodeId i = e.source.value >= a_first && e.source.value < a_first + ka ? e.source : e.target;
      const NodeId j = i == e.source ? e.target : e.source;
      const auto it = std::lower_bound(links.begin(), links.end(), static_cast<int>(i.value - a_first),
                                       [](const keypoints::SegmentLink& l, int a) { return l.a < a; });
      if (it != links.end() && it->a == static_cast<int>(i.value - a_first) &&
          it->b == static_cast<int>(j.value - b_first))
        pair.push_back(e);
    }
  }
  if (pair.empty() && fallback && options.fallback_edge)  // no pair passes an infinite threshold: the best one
    Associate(h.data() + a_first * d, ka, a_first, h.data() + b_first * d, kb, b_first, d,
              std::numeric_limits<float>::infinity(), /*fallback=*/true, /*associate_all=*/false, buffer, &pair);
  out->insert(out->end(), pair.begin(), pair.end());
}

}  // namespace

std::vector<std::uint32_t> FrameOffsets(const TopologicalMap& map) {
  const std::size_t f = map.NumFrames();
  Require(map.NumNodes() < std::numeric_limits<std::uint32_t>::max(),
          "map: too many nodes for 32-bit node ids");
  std::vector<std::uint32_t> offsets(f + 1, 0);
  std::uint32_t previous = 0;
  for (std::size_t i = 0; i < map.nodes.size(); ++i) {
    const std::uint32_t frame = map.nodes[i].frame.value;
    // (if/throw, not Require: the message is built only on failure, not per node)
    if (frame >= f) throw Error("map: node " + std::to_string(i) + " refers to a missing frame");
    if (frame < previous)
      throw Error("map: nodes are not grouped by frame at node " + std::to_string(i));
    previous = frame;
    ++offsets[frame + 1];
  }
  for (std::size_t k = 0; k < f; ++k) offsets[k + 1] += offsets[k];
  return offsets;
}

void CanonicalizeEdges(std::vector<Edge>* edges) {
  std::sort(edges->begin(), edges->end(), [](const Edge& a, const Edge& b) {
    if (a.source != b.source) return a.source < b.source;
    if (a.target != b.target) return a.target < b.target;
    if (a.type != b.type) return a.type < b.type;
    return a.similarity > b.similarity;
  });
  edges->erase(std::unique(edges->begin(), edges->end(),
                           [](const Edge& a, const Edge& b) {
                             return a.source == b.source && a.target == b.target &&
                                    a.type == b.type;
                           }),
               edges->end());
}

std::vector<Edge> BuildIntraEdges(const TopologicalMap& map, IntraMode mode, FrameId first_frame,
                                  const std::vector<bool>* without) {
  const std::vector<std::uint32_t> offsets = FrameOffsets(map);
  const std::uint32_t num_frames = static_cast<std::uint32_t>(map.NumFrames());
  Require(first_frame.value <= num_frames,
          "BuildIntraEdges: first_frame " + std::to_string(first_frame.value) +
              " is past the last frame (" + std::to_string(num_frames) + " frames)");
  Require(!without || without->size() == map.NumNodes(), "BuildIntraEdges: flags size != map nodes");
  std::vector<Edge> edges;
  std::vector<float> xs, ys;
  std::vector<std::uint32_t> kept;  // the frame's nodes taking part, in id order
  for (std::uint32_t f = first_frame.value; f < num_frames; ++f) {
    kept.clear();
    for (std::uint32_t i = offsets[f]; i < offsets[f + 1]; ++i)
      if (!without || !(*without)[i]) kept.push_back(i);
    if (mode == IntraMode::kComplete) {
      for (std::size_t i = 0; i < kept.size(); ++i)
        for (std::size_t j = i + 1; j < kept.size(); ++j)
          edges.push_back(Edge{NodeId(kept[i]), NodeId(kept[j]), EdgeType::kIntra, 0.f});
      continue;
    }
    xs.clear();
    ys.clear();
    for (std::uint32_t i : kept) {
      xs.push_back(map.nodes[i].x);
      ys.push_back(map.nodes[i].y);
    }
    for (auto [i, j] : DelaunayEdges(xs, ys))
      edges.push_back(Edge{NodeId(kept[i]), NodeId(kept[j]), EdgeType::kIntra, 0.f});
  }
  return edges;  // frames in order, each sorted: already canonical and sorted
}

std::vector<Edge> AssociateFrames(const Matrix& a, NodeId a_first, const Matrix& b,
                                  NodeId b_first, float threshold, bool fallback,
                                  bool associate_all) {
  Require(a.rows() == 0 || b.rows() == 0 || a.cols() == b.cols(),
          "AssociateFrames: descriptor sizes differ (" + std::to_string(a.cols()) + " vs " +
              std::to_string(b.cols()) + ")");
  const std::uint64_t a_end = std::uint64_t{a_first.value} + a.rows();
  const std::uint64_t b_end = std::uint64_t{b_first.value} + b.rows();
  Require(a.rows() == 0 || b.rows() == 0 || a_end <= b_first.value || b_end <= a_first.value,
          "AssociateFrames: the node id ranges of the two frames overlap");
  std::vector<Edge> out;
  std::vector<float> buffer;
  Associate(a.data(), a.rows(), a_first.value, b.data(), b.rows(), b_first.value, a.cols(),
            threshold, fallback, associate_all, &buffer, &out);
  CanonicalizeEdges(&out);
  return out;
}

std::vector<Edge> BuildInterEdges(const TopologicalMap& map, const GraphOptions& options,
                                  FrameId first_frame, const keypoints::KeypointOptions& keypoints) {
  RequireValid(options, "BuildInterEdges");
  RequireValid(keypoints, "BuildInterEdges");
  const std::vector<std::uint32_t> offsets = FrameOffsets(map);
  const std::int64_t num_frames = static_cast<std::int64_t>(map.NumFrames());
  Require(first_frame.value <= num_frames,
          "BuildInterEdges: first_frame " + std::to_string(first_frame.value) +
              " is past the last frame (" + std::to_string(num_frames) + " frames)");
  Require(static_cast<std::size_t>(map.descriptors.rows()) == map.NumNodes(),
          "BuildInterEdges: map.descriptors has " + std::to_string(map.descriptors.rows()) +
              " rows but the map has " + std::to_string(map.NumNodes()) + " nodes");
  if (options.association != Association::kDescriptor) {
    Require(keypoints.enabled(), std::string("BuildInterEdges: association '") +
                                     AssociationName(options.association) + "' needs a keypoint method");
    Require(map.keypoints.size() == map.NumFrames(),
            std::string("the map has no keypoints for association '") + AssociationName(options.association) +
                "' (build it with --keypoints sift, rootsift or orb)");
  }
  const std::int64_t window = options.inter_window;
  std::vector<Edge> out;
  std::vector<float> buffer;
  auto associate = [&](std::int64_t t, std::int64_t tp, bool fallback) {
    // Window (and loop-closing) edges stay within a session: the links
    // between sessions are cross-session edges, verified (sessions/).
    if (map.frames[static_cast<std::size_t>(t)].session != map.frames[static_cast<std::size_t>(tp)].session) return;
    AssociatePair(map, offsets, t, tp, options, keypoints, fallback, &buffer, &out);
  };
  for (std::int64_t tp = std::max<std::int64_t>(first_frame.value, 1); tp < num_frames; ++tp)
    for (std::int64_t d = 1; d <= window && tp - d >= 0; ++d) associate(tp - d, tp, d == 1);
  if (options.close_loop && first_frame.value < num_frames) {
    for (std::int64_t d = 1; d <= window; ++d) {
      if (num_frames - d <= window) continue;  // already a regular pair
      for (std::int64_t t = num_frames - d; t < num_frames; ++t)
        associate(t, t + d - num_frames, d == 1);
    }
  }
  CanonicalizeEdges(&out);
  return out;
}

}  // namespace robohop
