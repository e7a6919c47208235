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
  std::string build_options_json; // options the map was built with

  std::size_t NumFrames() const { return frames.size(); }
  std::size_t NumNodes() const { return nodes.size(); }
  std::size_t CountEdges(EdgeType type) const;

  // Nodes of one frame as a contiguous id range [first, last). O(log N).
  std::pair<NodeId, NodeId> FrameNodes(FrameId frame) const;

  // Throws robohop::Error describing the first inconsistency found (ids out
  // of order, edge endpoints out of range, descriptor rows != nodes, ...).
  void Validate() const;
};

}  // namespace robohop
