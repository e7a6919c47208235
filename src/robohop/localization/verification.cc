#include "robohop/localization/verification.h"

#include <algorithm>
#include <map>

#include "robohop/core/error.h"
#include "robohop/localization/localizer.h"

namespace robohop {

std::vector<FrameId> TopVotedFrames(const std::vector<NodeMatch>& matches, std::size_t k) {
  std::map<FrameId, std::pair<int, float>> tally;
  for (const NodeMatch& m : matches) {
    auto& t = tally[m.frame];
    ++t.first;
    t.second += m.similarity;
  }
  std::vector<std::pair<FrameId, std::pair<int, float>>> ranked(tally.begin(), tally.end());
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.second.first != b.second.first ? a.second.first > b.second.first : a.second.second > b.second.second;
  });
  std::vector<FrameId> out;
  for (std::size_t i = 0; i < ranked.size() && i < k; ++i) out.push_back(ranked[i].first);
  return out;
}

FrameVerification VerifyFrames(const TopologicalMap& map, const FrameKeypoints& query,
                               const std::vector<FrameId>& candidates, const keypoints::KeypointOptions& options) {
  Require(map.keypoints.size() == map.NumFrames(),
          "keypoint verification: the map has no keypoints (build it with --keypoints sift, rootsift or orb)");
  FrameVerification out;
  keypoints::FrameMatches best;
  for (FrameId f : candidates) {
    Require(f.value < map.NumFrames(), "keypoint verification: frame " + std::to_string(f.value) + " out of range");
    keypoints::FrameMatches m = keypoints::MatchFrames(query, map.keypoints[f.value], options);
    if (static_cast<int>(m.matches.size()) > out.inliers) {
      out.frame = f;
      out.inliers = static_cast<int>(m.matches.size());
      best = std::move(m);
    }
  }
  if (!out.frame) return out;
  const NodeId first = map.FrameNodes(*out.frame).first;
  for (const keypoints::SegmentLink& l :
       keypoints::LinkSegments(query, map.keypoints[out.frame->value], best, options))
    out.segment_nodes.emplace_back(static_cast<std::uint32_t>(l.a), NodeId(first.value + static_cast<std::uint32_t>(l.b)));
  return out;
}

void RematchVerified(const FrameVerification& v, const std::function<float(std::uint32_t, NodeId)>& similarity,
                     std::vector<NodeMatch>* matches) {
  if (!v.frame) return;
  for (const auto& segment_node : v.segment_nodes) {
    // Not a structured binding: clang 14 (the sanitizer build) cannot capture one in a lambda.
    const std::uint32_t segment = segment_node.first;
    const NodeId node = segment_node.second;
    const NodeMatch verified{segment, node, *v.frame, similarity(segment, node)};
    auto it = std::find_if(matches->begin(), matches->end(),
                           [&](const NodeMatch& m) { return m.query_segment == segment; });
    if (it == matches->end())
      matches->push_back(verified);
    else
      *it = verified;
  }
  std::sort(matches->begin(), matches->end(),
            [](const NodeMatch& a, const NodeMatch& b) { return a.query_segment < b.query_segment; });
}

}  // namespace robohop
