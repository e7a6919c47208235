// Keypoint verification of localization (issue 14): the map frames a query
// votes for most are matched with the query's keypoints (keypoints/
// keypoints.h: mutual nearest neighbours, ratio test, RANSAC); the frame
// with the most verified matches is the query's frame, and the query's
// segments that share verified matches with a segment of that frame are
// matched to its node.
#pragma once

#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/keypoints/keypoints.h"

namespace robohop {

struct NodeMatch;

// The `k` frames with the most matches (ties: larger similarity sum, then
// lower id), best first.
std::vector<FrameId> TopVotedFrames(const std::vector<NodeMatch>& matches, std::size_t k);

struct FrameVerification {
  std::optional<FrameId> frame;  // the candidate with most verified matches; none when none verified
  int inliers = 0;               // its verified matches
  // (query segment, node of `frame`) for each query segment linked to a
  // segment of `frame` (keypoints::LinkSegments, query -> map).
  std::vector<std::pair<std::uint32_t, NodeId>> segment_nodes;
};

// Verifies `candidates` (frames of `map`, which must hold keypoints) against
// the query's keypoints. Ties in inliers go to the earlier candidate.
// Throws robohop::Error when the map has no keypoints or a candidate is out
// of range.
FrameVerification VerifyFrames(const TopologicalMap& map, const FrameKeypoints& query,
                               const std::vector<FrameId>& candidates, const keypoints::KeypointOptions& options);

// Applies a verification to one query's matches: every linked query segment
// is matched to its node of the verified frame (replacing its match, or
// added when it had none), with similarity `similarity(segment, node)`;
// the matches end sorted by query segment. Nothing changes when no frame
// was verified.
void RematchVerified(const FrameVerification& verification,
                     const std::function<float(std::uint32_t, NodeId)>& similarity, std::vector<NodeMatch>* matches);

}  // namespace robohop
