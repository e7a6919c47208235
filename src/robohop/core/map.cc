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
  for (std::size_t i = 0; i < frames.size(); ++i)
    Require(frames[i].id.value == i, "map: frame " + std::to_string(i) + " has a wrong id");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    Require(n.id.value == i, "map: node " + std::to_string(i) + " has a wrong id");
    Require(n.frame.value < frames.size(),
            "map: node " + std::to_string(i) + " refers to a missing frame");
    Require(i == 0 || nodes[i - 1].frame <= n.frame,
            "map: nodes are not grouped by frame at node " + std::to_string(i));
  }
  Require(segments.size() == nodes.size(), "map: segment count differs from node count");
  Require(static_cast<std::size_t>(descriptors.rows()) == nodes.size(),
          "map: descriptor rows (" + std::to_string(descriptors.rows()) +
              ") differ from node count (" + std::to_string(nodes.size()) + ")");
  if (clip) Require(static_cast<std::size_t>(clip->rows()) == nodes.size(),
                    "map: CLIP rows differ from node count");
  for (const Edge& e : edges) {
    Require(e.source < e.target && e.target.value < nodes.size(),
            "map: edge (" + std::to_string(e.source.value) + ", " +
                std::to_string(e.target.value) + ") is out of range or not canonical");
    const bool same_frame = nodes[e.source.value].frame == nodes[e.target.value].frame;
    Require(same_frame == (e.type == EdgeType::kIntra),
            "map: edge (" + std::to_string(e.source.value) + ", " +
                std::to_string(e.target.value) + ") has a type that contradicts its frames");
  }
}

}  // namespace robohop
