// Links across sessions (issue 26, item 3): the nodes of one traversal of a
// multi-session map joined to the nodes of the traversals before it by
// cross-session edges (EdgeType::kCrossSession), found the way RoboHop
// localizes (Sec. III-C) and then verified:
//  1. retrieval: first the `prefilter_frames` earlier frames most similar
//     to the new frame by their frame descriptors (the mean of their
//     nodes' Eq. 2 aggregated descriptors, searched with the retrieval
//     index, localization/index.h: exact below its auto threshold of frames);
//     then every node of the new frame votes,
//     with its aggregated descriptor (the Localizer's), for the frame of
//     its best node among those frames' nodes (among all earlier nodes
//     when prefilter_frames is 0) above `vote_threshold`; the
//     `candidate_frames` most voted frames are the frame's candidates;
//  2. segment matching in each candidate pair: mutual nearest neighbours
//     above `match_threshold` (on h^0 by default);
//  3. verification: keypoints + RANSAC (keypoints::MatchFrames) when both
//     frames' sessions hold keypoints of one method: a pair is verified
//     when at least `min_inliers` keypoint matches survive RANSAC, and its
//     edges are the segment matches agreeing on the frames' shift (or, by
//     `keypoint_edges`, those keypoints::LinkSegments confirms, or its
//     links); otherwise the frames' consensus shift (localization/
//     alignment.h): verified when at least `min_matches` matches agree on
//     it, the edges those matches.
// Only verified pairs give edges, each with its similarity (h^0 . h^0) and
// the pair's inliers.
//
//   LinkResult r = sessions::LinkSession(map, 1, LinkOptions{});
//   map.edges.insert(map.edges.end(), r.edges.begin(), r.edges.end());
//
// Deterministic: no randomness but RANSAC's, which OpenCV seeds itself, so
// the same map and options give the same result whatever the threads.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/core/progress.h"
#include "robohop/localization/alignment.h"

namespace robohop::sessions {

// How a candidate frame pair is verified.
enum class LinkVerification {
  kAuto,       // keypoints when both frames' sessions hold keypoints of one method, else the shift
  kKeypoints,  // keypoints + RANSAC; refused when a session holds none
  kShift,      // the frames' consensus shift
};
inline constexpr std::array<fields::EnumName<LinkVerification>, 3> kLinkVerificationNames{
    {{LinkVerification::kAuto, "auto"},
     {LinkVerification::kKeypoints, "keypoints"},
     {LinkVerification::kShift, "shift"}}};
constexpr std::span<const fields::EnumName<LinkVerification>> EnumNames(LinkVerification) {
  return kLinkVerificationNames;
}

// Which segment matches of a keypoint-verified pair become edges.
enum class KeypointEdges {
  kShift,      // the matches agreeing on the frames' shift (RANSAC verified the pair)
  kConfirmed,  // the matches whose segments keypoints::LinkSegments links
  kLinks,      // the LinkSegments links themselves, matched or not
};
inline constexpr std::array<fields::EnumName<KeypointEdges>, 3> kKeypointEdgesNames{
    {{KeypointEdges::kShift, "shift"}, {KeypointEdges::kConfirmed, "confirmed"}, {KeypointEdges::kLinks, "links"}}};
constexpr std::span<const fields::EnumName<KeypointEdges>> EnumNames(KeypointEdges) { return kKeypointEdgesNames; }

struct LinkOptions {
  // Retrieval: the most voted frames of the earlier sessions examined per
  // frame of the new one.
  int candidate_frames = 5;
  // Retrieval's first stage: the earlier frames, most similar by frame
  // descriptor, whose nodes a new frame's nodes vote among; 0: all earlier
  // nodes (exhaustive: O(nodes^2) over a merge, an hour for 1M nodes).
  // With it the votes cost O(nodes x prefilter_frames x nodes per frame)
  // and the frame search O(frames^2 x D), frames being ~50x fewer than
  // nodes. Tuned on Gardens Point day_right frames 0-99 against day_left's
  // 200: 5, 10, 20, 50 link 89, 90, 93, 94% of the frames (SIFT maps: 82,
  // 82, 85, 86%), exhaustive 94% (86%); precision 0.99-1.0 throughout.
  int prefilter_frames = 50;
  // Eq. 2 layers of the descriptors that vote (the Localizer's default).
  int layers = 2;
  // A node votes when its best node is more similar than this; unset: the
  // map's describer's localization threshold (DefaultMatchThreshold).
  std::optional<double> vote_threshold;
  // Segment matching: Eq. 2 layers of the descriptors matched (0: h^0, as
  // Eq. 1), and the similarity a mutual match needs; unset: 0.02 below the
  // map's describer's Eq. 1 threshold (DefaultInterThreshold: 0.93 for
  // classical), as another traversal sees a place under another light and
  // from a little aside (tuned on Gardens Point day_right frames 0-99
  // against day_left: at Eq. 1's 0.95, 59% of the frames linked; at 0.93,
  // 94% at precision 0.995).
  int match_layers = 0;
  std::optional<double> match_threshold;
  LinkVerification verification = LinkVerification::kAuto;
  // Shift verification: fewest matches agreeing on the shift, and the
  // consensus window (half widths, localization/alignment.h).
  int min_matches = 4;
  double shift_tolerance = kAlignTolerance;
  // Keypoint verification: fewest matches surviving RANSAC (the map's other
  // keypoint options are the session's own). Below the keypoint module's
  // 15: RANSAC between two traversals keeps fewer (SIFT on Gardens Point
  // day_right frames 0-99 against day_left: 15 links 73% of the frames, 12
  // links 86% at precision 0.999).
  int min_inliers = 12;
  KeypointEdges keypoint_edges = KeypointEdges::kShift;
  // Worker threads (0: one per core). The result does not depend on it.
  int threads = 0;

  template <class V>
  void Describe(V& v) {
    using fields::In;
    v(candidate_frames, {.name = "candidate_frames", .range = In(1, 100), .unit = "frames",
                         .doc = "retrieval: the most voted frames of the earlier sessions examined per new frame"});
    v(prefilter_frames, {.name = "prefilter_frames", .range = In(0, 1000000), .unit = "frames",
                         .doc = "retrieval: the earlier frames most similar by frame descriptor (mean of the "
                                "nodes' voting descriptors) whose nodes a new frame's nodes vote among (0: all "
                                "earlier nodes, exhaustive)"});
    v(layers, {.name = "layers", .range = In(0, 8), .unit = "layers",
               .doc = "retrieval: Eq. 2 aggregation layers of the voting descriptors"});
    v(vote_threshold, {.name = "vote_threshold", .range = In(-1, 1), .unit = "cosine",
                       .doc = "retrieval: a node votes when its best node is more similar (default: the "
                              "describer's localization threshold)"});
    v(match_layers, {.name = "match_layers", .range = In(0, 8), .unit = "layers",
                     .doc = "segment matching: Eq. 2 layers of the matched descriptors (0: h^0, as Eq. 1)"});
    v(match_threshold, {.name = "match_threshold", .range = In(-1, 1), .unit = "cosine",
                        .doc = "segment matching: a mutual nearest neighbour needs this similarity (default: 0.02 "
                               "below the describer's Eq. 1 threshold)"});
    v(verification, {.name = "verification",
                     .doc = "auto (keypoints when both sessions have them, else the shift), keypoints or shift"});
    v(min_matches, {.name = "min_matches", .range = In(1, 10000), .unit = "matches",
                    .doc = "shift verification: fewest segment matches agreeing on the frames' shift"});
    v(shift_tolerance, {.name = "shift_tolerance", .range = {.lo = 0, .hi = 2, .lo_open = true}, .unit = "half widths",
                        .doc = "shift verification: the consensus window"});
    v(min_inliers, {.name = "min_inliers", .range = In(4, 100000), .unit = "matches",
                    .doc = "keypoint verification: fewest keypoint matches surviving RANSAC"});
    v(keypoint_edges, {.name = "keypoint_edges",
                       .doc = "keypoint verification: the edges of a verified pair: the matches agreeing on the "
                              "shift, the matches keypoint links confirm, or the keypoint links"});
    v(threads, {.name = "threads", .range = In(0, 1024), .doc = "worker threads (0: one per core)"});
  }
  // The declared ranges and choices (fields::CheckRanges), naming the
  // field ("candidate_frames must be in [1, 100], got 0"). No rule joins two
  // fields; what depends on the map (keypoints) LinkSession checks.
  bool IsValid(std::string* error) const;
};

// One candidate frame pair examined.
struct FramePairLink {
  FrameId a;  // the frame of an earlier session
  FrameId b;  // the frame of the session linked
  std::uint32_t votes = 0;    // b's nodes voting for a
  std::uint32_t matches = 0;  // mutual segment matches above match_threshold
  // Keypoint matches surviving RANSAC (keypoints) or matches agreeing on the
  // shift (shift).
  std::uint32_t inliers = 0;
  std::uint32_t edges = 0;   // edges it gave (0 unless verified)
  float score = 0.f;         // mean similarity of the kept matches (0: none)
  bool keypoints = false;    // verified by keypoints (else by the shift)
  bool verified = false;
};

struct LinkResult {
  // kCrossSession, canonical, sorted by (source, target), one per node pair
  // (the highest similarity kept when two pairs give it); `inliers` is the
  // pair's.
  std::vector<Edge> edges;
  // Every candidate pair examined, by b then by rank (most votes first).
  std::vector<FramePairLink> pairs;
  std::size_t frames = 0;          // frames of the session linked
  std::size_t frames_linked = 0;   // of which at least one edge joins
};

// Links the nodes of session `session` of `map` to the nodes of every
// earlier session (0 .. session - 1); session 0 gets nothing. The map's
// cross-session edges take no part (Eq. 2 aggregation leaves them out).
// `progress` gets (frames done, frames of the session), called from one
// thread at a time; false cancels (robohop::Error "linking cancelled").
// Throws robohop::Error on invalid options (naming the field), a session
// out of range, sessions whose descriptors differ (naming both), or
// verification keypoints when a session holds no keypoints. O(frames x
// (earlier frames x D + prefilter_frames x nodes per frame^2 x D +
// candidate_frames x pair matching)); with prefilter_frames 0, O(frames x
// (earlier nodes x D + ...)).
LinkResult LinkSession(const TopologicalMap& map, std::uint32_t session, const LinkOptions& options,
                       const ProgressCallback& progress = {});

// The descriptors linking votes and matches with (h^layers and
// h^match_layers, rows normalized) and, when prefilter_frames > 0, the
// frame descriptors (per frame the normalized mean of its nodes' h^layers
// rows; a frame without nodes: zero). Cross-session edges take no part, so
// they stay valid while links are added: a merge computes them once for all
// the sessions it links instead of once per session.
struct LinkDescriptors {
  std::vector<Matrix> layers;  // [0] = h^1, ... (normalized)
  Matrix frames;               // NumFrames rows (normalized); empty unless prefilter_frames > 0
  const Matrix& Layer(const TopologicalMap& map, int l) const { return l == 0 ? map.descriptors : layers[l - 1]; }
};
LinkDescriptors ComputeLinkDescriptors(const TopologicalMap& map, const LinkOptions& options);
// As above, with descriptors ComputeLinkDescriptors(map, options) gave for
// this map's nodes and its sessions' own edges.
LinkResult LinkSession(const TopologicalMap& map, std::uint32_t session, const LinkOptions& options,
                       const LinkDescriptors& descriptors, const ProgressCallback& progress = {});

}  // namespace robohop::sessions
