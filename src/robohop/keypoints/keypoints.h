// Keypoint association (issue 14; the paper's limitation (a), and what the
// authors' released code does with SuperPoint + LightGlue): local features
// detected once per image (SIFT, RootSIFT or ORB from OpenCV), matched
// between two frames (mutual nearest neighbours, Lowe's ratio test, then
// RANSAC on the fundamental matrix or a homography), and segments of the two
// frames linked when they share enough verified matches.
//
//   FrameKeypoints a = keypoints::Detect(image_a, segments_a, options);
//   FrameKeypoints b = keypoints::Detect(image_b, segments_b, options);
//   keypoints::FrameMatches m = keypoints::MatchFrames(a, b, options);
//   for (const keypoints::SegmentLink& l : keypoints::LinkSegments(a, b, m, options)) ...
//
// Deterministic: the same images give the same keypoints, matches and links.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"
#include "robohop/core/types.h"

namespace robohop::keypoints {

// The local features: none (no keypoints), sift, rootsift (SIFT detected
// and stored, matched with the Hellinger kernel: L1-normalised square roots)
// or orb (binary, Hamming; the fast one).
enum class KeypointMethod { kNone, kSift, kRootSift, kOrb };
inline constexpr fields::EnumName<KeypointMethod> kKeypointMethodNames[] = {{KeypointMethod::kNone, "none"},
                                                                            {KeypointMethod::kSift, "sift"},
                                                                            {KeypointMethod::kRootSift, "rootsift"},
                                                                            {KeypointMethod::kOrb, "orb"}};
constexpr std::span<const fields::EnumName<KeypointMethod>> EnumNames(KeypointMethod) { return kKeypointMethodNames; }

// Geometric verification of tentative matches: fundamental (any rigid
// scene, 8-point RANSAC), homography (pure rotation or a plane, 4-point
// RANSAC) or none.
enum class VerificationModel { kFundamental, kHomography, kNone };
inline constexpr fields::EnumName<VerificationModel> kVerificationModelNames[] = {
    {VerificationModel::kFundamental, "fundamental"},
    {VerificationModel::kHomography, "homography"},
    {VerificationModel::kNone, "none"}};
constexpr std::span<const fields::EnumName<VerificationModel>> EnumNames(VerificationModel) {
  return kVerificationModelNames;
}

struct KeypointOptions {
  KeypointMethod method = KeypointMethod::kNone;
  int max_keypoints = 1000;  // strongest kept per image, [16, 100000]
  // Matching: a -> b nearest neighbour kept when its distance is below
  // `ratio` times the second nearest's (Lowe), (0, 1]; and, with `mutual`,
  // only when b's nearest neighbour in a is that keypoint again.
  float ratio = 0.8f;
  bool mutual = true;
  // Geometric verification of the tentative matches (VerificationModel).
  // Inlier threshold in pixels (0, 100]; RANSAC confidence (0, 1).
  VerificationModel model = VerificationModel::kFundamental;
  double ransac_px = 3.0;
  double ransac_confidence = 0.999;
  // A frame pair with fewer verified matches shares none, [4, 100000] (the
  // models need 8 or 4 points).
  int min_inliers = 15;
  // Segment links: two segments are linked when they share at least
  // `min_shared` verified matches and `shared / min(n_a, n_b)` (n: the
  // keypoints inside each segment) is at least `min_score`. [1, 100000],
  // [0, 1].
  int min_shared = 3;
  double min_score = 0.1;

  bool enabled() const { return method != KeypointMethod::kNone; }

  // The fields, once (core/fields.h); aliases are the names the CLI and
  // Python knew them by before (--keypoints, --keypoint-ratio,
  // --min-link-score).
  template <class V>
  void Describe(V& v) {
    using fields::In, fields::OpenClosed;
    v(method, {.name = "method", .doc = "local features per frame: none, sift, rootsift or orb (for graph."
                                        "association and keypoint verification)",
               .alias = "keypoints"});
    v(max_keypoints, {.name = "max_keypoints", .range = In(16, 100000), .unit = "keypoints",
                      .doc = "strongest keypoints kept per image", .alias = "max_keypoints"});
    v(ratio, {.name = "ratio", .range = OpenClosed(0, 1), .doc = "matching: Lowe's ratio test",
              .alias = "keypoint_ratio"});
    v(mutual, {.name = "mutual", .doc = "matching: keep only mutual nearest neighbours"});
    v(model, {.name = "model", .doc = "verification: fundamental (8-point RANSAC), homography (4-point) or none",
              .alias = "keypoint_model"});
    v(ransac_px, {.name = "ransac_px", .range = OpenClosed(0, 100), .unit = "px",
                  .doc = "verification: RANSAC inlier threshold", .alias = "ransac_px"});
    v(ransac_confidence, {.name = "ransac_confidence", .range = {.lo = 0, .hi = 1, .lo_open = true, .hi_open = true},
                          .doc = "verification: RANSAC confidence"});
    v(min_inliers, {.name = "min_inliers", .range = In(4, 100000), .unit = "matches",
                    .doc = "verification: a frame pair with fewer verified matches shares none",
                    .alias = "min_inliers"});
    v(min_shared, {.name = "min_shared", .range = In(1, 100000), .unit = "matches",
                   .doc = "links: fewest verified matches two segments share", .alias = "min_shared"});
    v(min_score, {.name = "min_score", .range = In(0, 1),
                  .doc = "links: fewest shared matches per keypoint of the sparser segment",
                  .alias = "min_link_score"});
  }
  // The declared ranges and choices (Describe); says which field broke
  // which rule.
  bool IsValid(std::string* error) const;
};

// Detects up to `options.max_keypoints` keypoints in `image_bgr` (8-bit, 1
// or 3 channels) and assigns each to the smallest of `segments` (masks of
// the image's size) whose mask holds it. Empty for method "none". Throws
// robohop::Error on invalid options, an empty image, or masks of another
// size.
FrameKeypoints Detect(const cv::Mat& image_bgr, const std::vector<Segment>& segments,
                      const KeypointOptions& options);

// Verified matches between two frames' keypoints.
struct FrameMatches {
  std::vector<std::pair<int, int>> matches;  // (keypoint of a, keypoint of b), verified
  int tentative = 0;                          // after the ratio and mutual tests
  bool verified() const { return !matches.empty(); }
};

// Matches a's keypoints to b's (see KeypointOptions). No matches when either
// frame has none or fewer than `min_inliers` survive verification. Throws
// robohop::Error on invalid options or descriptors that differ in size, or
// that do not fit the method (ORB's 32 bytes, SIFT's 128).
FrameMatches MatchFrames(const FrameKeypoints& a, const FrameKeypoints& b, const KeypointOptions& options);

// Two segments (local indices in frames a and b) sharing verified matches.
struct SegmentLink {
  int a = 0, b = 0;
  int shared = 0;     // verified matches between them
  double score = 0;   // shared / min(keypoints in a, keypoints in b), (0, 1]
};

// For every segment of a, its best-linked segment of b (most shared
// matches; ties to the higher score, then the lower index) among those
// passing `min_shared` and `min_score`, as Eq. 1 keeps one argmax per
// segment. Sorted by a.
std::vector<SegmentLink> LinkSegments(const FrameKeypoints& a, const FrameKeypoints& b,
                                      const FrameMatches& matches, const KeypointOptions& options);

}  // namespace robohop::keypoints
