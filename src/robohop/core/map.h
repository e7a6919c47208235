// The in-memory topological map: frames, nodes (with their segments),
// level-0 node descriptors h^0, optional CLIP vectors, and edges.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robohop/core/matrix.h"
#include "robohop/core/types.h"

namespace robohop {

// One traversal of a multi-session map (one `robohop map` run, or one input
// of `robohop merge`). Its frames are contiguous in TopologicalMap::frames.
struct Session {
  std::string id{};       // stable: 32 lower-case hex digits, never changed by a merge
  std::string name{};     // the user's name for it ("day_left", "night"), may be ""
  std::string created{};  // ISO 8601 UTC, "2026-12-22T06:30:00Z"; "" when unknown
  std::string source{};   // where its images came from (folder, list, bag), may be ""
  std::string build_options_json{};  // the options it was built with (mapping/ reads them)
  std::string descriptor_name{};     // e.g. "classical-v1"
  std::int64_t descriptor_dim = 0;
};

// A node's stable key: its session (the index into TopologicalMap::sessions;
// reports write the session's id) and its index among that session's nodes.
// A merge never changes it.
struct NodeKey {
  std::uint32_t session = 0;
  std::uint32_t index = 0;
  bool operator==(const NodeKey&) const = default;
};

// A node an older session saw that a newer session, verified at the same
// place, no longer observes (sessions/ marks them; limitation (b)).
struct StaleNode {
  NodeId node;
  std::uint32_t last_seen_session = 0;  // the newest session that observed it
  std::uint32_t stale_in_session = 0;   // the session that saw the place without it
};

// Makes a fresh session id (128 random bits as 32 hex digits).
std::string NewSessionId();

struct TopologicalMap {
  std::vector<Frame> frames;      // frames[i].id == FrameId(i)
  std::vector<Node> nodes;        // nodes[i].id == NodeId(i), grouped by frame
  std::vector<Segment> segments;  // segments[i] belongs to nodes[i]
  Matrix descriptors;             // nodes.size() x D, rows l2-normalized (h^0)
  std::optional<Matrix> clip;     // nodes.size() x C, when computed
  std::vector<Edge> edges;        // canonical, intra and inter
  // Local features, one entry per frame when the map was built with
  // keypoints (MapBuildOptions::keypoints), else empty.
  std::vector<FrameKeypoints> keypoints;
  std::string descriptor_name;    // e.g. "classical-v1", "npy", "dinov2_vits14"
  std::string build_options_json; // options the map was built with (its first session's)
  // The traversals, in frame order. Empty means one session without a
  // record (a map made in memory); storage writes one for it.
  std::vector<Session> sessions;
  // Nodes marked stale, sorted by node id (empty when none was marked).
  std::vector<StaleNode> stale_nodes;

  std::size_t NumFrames() const { return frames.size(); }
  std::size_t NumNodes() const { return nodes.size(); }
  std::size_t CountEdges(EdgeType type) const;

  // Nodes of one frame as a contiguous id range [first, last). O(log N).
  std::pair<NodeId, NodeId> FrameNodes(FrameId frame) const;

  // Sessions: at least 1 (the implicit one when `sessions` is empty).
  std::size_t NumSessions() const { return sessions.empty() ? 1 : sessions.size(); }
  // Frames [first, last) of session `s`. O(log F).
  std::pair<FrameId, FrameId> SessionFrames(std::uint32_t s) const;
  // Nodes [first, last) of session `s`. O(log N).
  std::pair<NodeId, NodeId> SessionNodes(std::uint32_t s) const;
  // The stable key of a node, and back (nullopt when no such node). O(log N).
  NodeKey KeyOf(NodeId node) const;
  std::optional<NodeId> NodeOf(NodeKey key) const;
  // The id of session `s` ("" for the implicit session).
  const std::string& SessionId(std::uint32_t s) const;
  // The stale mark of a node, or nullptr. O(log S).
  const StaleNode* StaleMark(NodeId node) const;

  // Throws robohop::Error describing the first inconsistency found (ids out
  // of order, edge endpoints out of range, descriptor rows != nodes, ...).
  void Validate() const;
};

}  // namespace robohop
