// Core value types of a segment-based topological map (RoboHop, Sec. III-A):
// frames (images), segments (masks), nodes (a segment with its centroid) and
// typed edges.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robohop/core/ids.h"
#include "robohop/core/rle.h"

namespace robohop {

// One image of a sequence.
struct Frame {
  FrameId id;               // position in the sequence, 0-based
  std::string source_path;  // where the image was read from ("" if generated)
  int width = 0;            // pixels
  int height = 0;           // pixels
  // Index into TopologicalMap::sessions of the traversal this frame belongs
  // to (0 in a map of one session). A session's frames are contiguous.
  std::uint32_t session = 0;
};

// Axis-aligned pixel box, inclusive-exclusive: [x, x+width) x [y, y+height).
struct BoundingBox {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const BoundingBox&) const = default;
};

// A segment of one image: its mask and geometry.
struct Segment {
  RleMask mask;
  BoundingBox bbox;
  std::int64_t area = 0;      // foreground pixels
  float centroid_x = 0.f;     // pixel centroid of the mask, x (column)
  float centroid_y = 0.f;     // pixel centroid of the mask, y (row)
  float predicted_iou = 0.f;  // from SAM-style generators, 0 when unknown
  float stability_score = 0.f;
};

// Computes bbox, area and centroid from a mask. O(H*W).
Segment MakeSegment(RleMask mask);

// A node of the map: one segment of one frame.
struct Node {
  NodeId id;
  FrameId frame;
  std::uint32_t segment_index = 0;  // index of the segment within its frame
  float x = 0.f;                    // pixel centroid
  float y = 0.f;
};

enum class EdgeType : std::uint8_t {
  kIntra = 0,         // between segments of one image (Delaunay / complete)
  kInter = 1,         // between segments of two images of one session (Eq. 1)
  kCrossSession = 2,  // between segments of two sessions (verified link, sessions/)
};

// "intra" / "inter" / "cross-session".
const char* EdgeTypeName(EdgeType type);
// Inter-image and cross-session edges join two images (planning cost 0).
inline bool JoinsImages(EdgeType type) { return type != EdgeType::kIntra; }

// An undirected edge in canonical form: source < target.
struct Edge {
  NodeId source;
  NodeId target;
  EdgeType type = EdgeType::kIntra;
  float similarity = 0.f;  // descriptor dot product (inter, cross-session), 0 for intra
  // Cross-session edges: the verified matches (keypoint inliers, or segment
  // matches agreeing with the frames' shift) of the frame pair that carried
  // the link; 0 for the other types.
  std::uint32_t inliers = 0;
};

// Canonical constructor: orders the endpoints so that source < target.
Edge MakeEdge(NodeId a, NodeId b, EdgeType type, float similarity = 0.f, std::uint32_t inliers = 0);

// Local features of one frame (keypoints/keypoints.h detects and matches
// them): positions at the frame's processing size, one descriptor of
// `descriptor_bytes` bytes each (128 for SIFT, 32 for ORB) and, per
// keypoint, the index within the frame of the smallest segment whose mask
// holds it, or -1 when none does.
struct FrameKeypoints {
  std::vector<float> x, y;                // pixels
  int descriptor_bytes = 0;               // 0 when there are no keypoints
  std::vector<std::uint8_t> descriptors;  // size() * descriptor_bytes, row-major
  std::vector<std::int32_t> segment;      // size() entries, -1 or [0, segments)

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  // Throws robohop::Error (naming `what`) unless the arrays agree in size,
  // descriptor_bytes is 32, 64 or 128 when there are keypoints, positions
  // are finite and inside width x height, and segment indices are -1 or
  // below `segments`.
  void Validate(int width, int height, std::size_t segments, const std::string& what) const;
};

}  // namespace robohop
