#include "robohop/core/map.h"

#include <algorithm>
#include <cstdio>
#include <random>

#include "robohop/core/error.h"

namespace robohop {

std::string NewSessionId() {
  std::random_device device;
  std::string id;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(device()));
    id += part;
  }
  return id;
}

std::pair<FrameId, FrameId> TopologicalMap::SessionFrames(std::uint32_t s) const {
  auto lo = std::lower_bound(frames.begin(), frames.end(), s,
                             [](const Frame& f, std::uint32_t v) { return f.session < v; });
  auto hi = std::upper_bound(lo, frames.end(), s,
                             [](std::uint32_t v, const Frame& f) { return v < f.session; });
  return {FrameId(static_cast<std::uint32_t>(lo - frames.begin())),
          FrameId(static_cast<std::uint32_t>(hi - frames.begin()))};
}

std::pair<NodeId, NodeId> TopologicalMap::SessionNodes(std::uint32_t s) const {
  const auto [first_frame, last_frame] = SessionFrames(s);
  auto lo = std::lower_bound(nodes.begin(), nodes.end(), first_frame,
                             [](const Node& n, FrameId f) { return n.frame < f; });
  auto hi = std::lower_bound(lo, nodes.end(), last_frame,
                             [](const Node& n, FrameId f) { return n.frame < f; });
  return {NodeId(static_cast<std::uint32_t>(lo - nodes.begin())),
          NodeId(static_cast<std::uint32_t>(hi - nodes.begin()))};
}

NodeKey TopologicalMap::KeyOf(NodeId node) const {
  Require(node.value < nodes.size(), "map: node " + std::to_string(node.value) + " is out of range");
  const std::uint32_t s = frames[nodes[node.value].frame.value].session;
  return NodeKey{s, node.value - SessionNodes(s).first.value};
}

std::optional<NodeId> TopologicalMap::NodeOf(NodeKey key) const {
  if (key.session >= NumSessions()) return std::nullopt;
  const auto [first, last] = SessionNodes(key.session);
  if (key.index >= last.value - first.value) return std::nullopt;
  return NodeId(first.value + key.index);
}

const std::string& TopologicalMap::SessionId(std::uint32_t s) const {
  static const std::string kImplicit;
  return s < sessions.size() ? sessions[s].id : kImplicit;
}

const StaleNode* TopologicalMap::StaleMark(NodeId node) const {
  auto it = std::lower_bound(stale_nodes.begin(), stale_nodes.end(), node,
                             [](const StaleNode& m, NodeId n) { return m.node < n; });
  return it != stale_nodes.end() && it->node == node ? &*it : nullptr;
}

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
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].id.value != i) throw Error("map: frame " + std::to_string(i) + " has a wrong id");
    if (frames[i].session >= NumSessions())
      throw Error("map: frame " + std::to_string(i) + " belongs to session " +
                  std::to_string(frames[i].session) + " of a map of " + std::to_string(NumSessions()));
    if (i > 0 && frames[i].session < frames[i - 1].session)
      throw Error("map: the frames of a session are not contiguous at frame " + std::to_string(i));
  }
  for (std::size_t s = 0; s < sessions.size(); ++s) {
    if (sessions[s].id.empty()) throw Error("map: session " + std::to_string(s) + " has no id");
    for (std::size_t t = 0; t < s; ++t)
      if (sessions[t].id == sessions[s].id)
        throw Error("map: sessions " + std::to_string(t) + " and " + std::to_string(s) + " have the same id " +
                    sessions[s].id);
  }
  for (std::size_t i = 0; i < stale_nodes.size(); ++i) {
    const StaleNode& m = stale_nodes[i];
    if (m.node.value >= nodes.size() || (i > 0 && !(stale_nodes[i - 1].node < m.node)) ||
        m.last_seen_session >= NumSessions() || m.stale_in_session >= NumSessions())
      throw Error("map: stale mark " + std::to_string(i) + " (node " + std::to_string(m.node.value) +
                  ") is out of range or out of order");
  }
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
    const FrameId fs = nodes[e.source.value].frame, ft = nodes[e.target.value].frame;
    const bool same_frame = fs == ft;
    const bool same_session = frames[fs.value].session == frames[ft.value].session;
    const bool ok = e.type == EdgeType::kIntra   ? same_frame
                    : e.type == EdgeType::kInter ? !same_frame && same_session
                    : e.type == EdgeType::kCrossSession ? !same_session
                                                        : false;
    if (!ok)
      throw Error("map: edge (" + std::to_string(e.source.value) + ", " +
                  std::to_string(e.target.value) + ") has a type that contradicts its frames or sessions");
  }
}

}  // namespace robohop
