#include "robohop/core/map.h"

#include <algorithm>

#include "robohop/core/error.h"

namespace robohop {

std::size_t TopologicalMap::CountEdges(EdgeType type) const {
  return static_cast<std::size_t>(
      std::count_if(edges.begin(), edges.end(), [&](const Edge& e) { return e.type == type; }));
}

std::pair<NodeId, NodeId> TopologicalMap::FrameNodes(FrameId frame) const {
  auto lo = std::lower_bound(nodes.begin(), nodes.end(), frame,
                             [](const Node& n, FrameId f) { return n.frame < f; });
  auto hi = std::upper_bound(lo, nodes.end(), frame,
                             [](FrameId f, const Node& n) { return f < n.frame; });
  return {NodeId(static_cast<std::uint32_t>(lo - nodes.begin())),
          NodeId(static_cast<std::uint32_t>(hi - nodes.begin()))};
}

void TopologicalMap::Validate() const {
  // if/throw rather than Require in the loops: Require's message would be
  // built for every node and edge, which dominated loading large maps.
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].id.value != i) throw Error("map: frame " + std::to_string(i) + " has a wrong id");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    if (n.id.value != i) throw Error("map: node " + std::to_string(i) + " has a wrong id");
    if (n.frame.value >= frames.size())
      throw Error("map: node " + std::to_string(i) + " refers to a missing frame");
    if (i > 0 && nodes[i - 1].frame > n.frame)
      throw Error("map: nodes are not grouped by frame at node " + std::to_string(i));
  }
  Require(segments.size() == nodes.size(), "map: segment count differs from node count");
  Require(static_cast<std::size_t>(descriptors.rows()) == nodes.size(),
          "map: descriptor rows (" + std::to_string(descriptors.rows()) +
              ") differ from node count (" + std::to_string(nodes.size()) + ")");
  if (clip) Require(static_cast<std::size_t>(clip->rows()) == nodes.size(),
                    "map: CLIP rows differ from node count");
  if (!keypoints.empty()) {
    Require(keypoints.size() == frames.size(), "map: keypoints of " + std::to_string(keypoints.size()) +
                                                   " frames in a map of " + std::to_string(frames.size()));
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const auto [first, last] = FrameNodes(FrameId(static_cast<std::uint32_t>(f)));
      keypoints[f].Validate(frames[f].width, frames[f].height, last.value - first.value,
                            "map: frame " + std::to_string(f));
    }
  }
  for (const Edge& e : edges) {
    if (!(e.source < e.target && e.target.value < nodes.size()))
      throw Error("map: edge (" + std::to_string(e.source.value) + ", " +
                  std::to_string(e.target.value) + ") is out of range or not canonical");
    const bool same_frame = nodes[e.source.value].frame == nodes[e.target.value].frame;
    if (same_frame != (e.type == EdgeType::kIntra))
      throw Error("map: edge (" + std::to_string(e.source.value) + ", " +
                  std::to_string(e.target.value) + ") has a type that contradicts its frames");
  }
}

}  // namespace robohop
