#include "robohop/keypoints/keypoints.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/keypoints/test_scenes.h"

namespace robohop::keypoints {
namespace {

using testing::RectSegment;
using testing::Texture;
using testing::View;

// Left and right halves of a view (split at column `split`).
std::vector<Segment> Halves(cv::Size size, int split) {
  return {RectSegment(size, {0, 0, split, size.height}), RectSegment(size, {split, 0, size.width - split, size.height})};
}

// The method by its declared name.
KeypointOptions Method(const std::string& method) {
  KeypointOptions o;
  o.method = fields::ParseEnum<KeypointMethod>(method, "method");
  return o;
}

// The names of the methods and verification models are declared once: each
// reads back as itself, another name is refused listing the choices.
TEST(Keypoints, EveryDeclaredMethodAndModelNameRoundTripsAndOthersAreRefused) {
  for (const auto& n : kKeypointMethodNames) {
    EXPECT_EQ(fields::ParseEnum<KeypointMethod>(n.name, "--keypoints"), n.value) << n.name;
    EXPECT_STREQ(fields::NameOf(n.value), n.name);
  }
  for (const auto& n : kVerificationModelNames) {
    EXPECT_EQ(fields::ParseEnum<VerificationModel>(n.name, "--keypoint-model"), n.value) << n.name;
    EXPECT_STREQ(fields::NameOf(n.value), n.name);
  }
  try {
    fields::ParseEnum<KeypointMethod>("surf", "--keypoints");
    ADD_FAILURE() << "surf accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--keypoints: none, sift, rootsift or orb, got 'surf'");
  }
  try {
    fields::ParseEnum<VerificationModel>("affine", "--keypoint-model");
    ADD_FAILURE() << "affine accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--keypoint-model: fundamental, homography or none, got 'affine'");
  }
}

TEST(Keypoints, OptionsNameTheFieldAtFault) {
  std::string error;
  EXPECT_TRUE(KeypointOptions{}.IsValid(&error));
  KeypointOptions o;
  o.ratio = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "ratio must be in (0, 1], got 0");
  o = {};
  o.min_inliers = 3;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.min_score = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(Keypoints, NoneDetectsNothing) {
  const cv::Mat img = Texture(160, 120, 1);
  EXPECT_TRUE(Detect(img, {}, KeypointOptions{}).empty());
}

TEST(Keypoints, DetectAssignsTheSmallestSegmentHoldingEachKeypoint) {
  const cv::Mat img = Texture(200, 120, 2);
  const cv::Size size = img.size();
  // Segment 0: the whole image; segment 1: a box inside it; keypoints in the
  // box belong to 1, all others to 0.
  const cv::Rect box(50, 30, 60, 50);
  const std::vector<Segment> segments = {RectSegment(size, {0, 0, 200, 120}), RectSegment(size, box)};
  for (const std::string method : {"sift", "orb"}) {
    KeypointOptions o = Method(method);
    o.max_keypoints = 300;
    const FrameKeypoints k = Detect(img, segments, o);
    ASSERT_GT(k.size(), 50u) << method;
    EXPECT_LE(k.size(), 300u) << method;
    EXPECT_EQ(k.descriptor_bytes, method == "orb" ? 32 : 128);
    EXPECT_NO_THROW(k.Validate(size.width, size.height, segments.size(), "test"));
    int in_box = 0;
    for (std::size_t i = 0; i < k.size(); ++i) {
      const bool inside = box.contains(cv::Point(static_cast<int>(k.x[i]), static_cast<int>(k.y[i])));
      EXPECT_EQ(k.segment[i], inside ? 1 : 0) << method << " keypoint " << i;
      in_box += inside;
    }
    EXPECT_GT(in_box, 3) << method;
    // Deterministic.
    const FrameKeypoints again = Detect(img, segments, o);
    EXPECT_EQ(again.x, k.x);
    EXPECT_EQ(again.descriptors, k.descriptors);
  }
  // A keypoint outside every mask has no segment.
  const FrameKeypoints k = Detect(img, {RectSegment(size, box)}, Method("sift"));
  ASSERT_FALSE(k.empty());
  bool any_outside = false;
  for (std::int32_t s : k.segment) any_outside |= s == -1;
  EXPECT_TRUE(any_outside);
  // Masks of another size are refused.
  EXPECT_THROW(Detect(img, {RectSegment({100, 60}, {0, 0, 10, 10})}, Method("sift")), Error);
}

TEST(Keypoints, MatchesOfAShiftedViewAreVerifiedAndConsistentWithTheShift) {
  const cv::Mat scene = Texture(400, 160, 3);
  const int width = 260, shift = 40;
  const cv::Mat a = View(scene, 0, width), b = View(scene, shift, width);
  for (const std::string method : {"sift", "rootsift", "orb"}) {
    for (const std::string model : {"fundamental", "homography"}) {
      KeypointOptions o = Method(method);
      o.model = fields::ParseEnum<VerificationModel>(model, "model");
      const FrameKeypoints ka = Detect(a, {}, o), kb = Detect(b, {}, o);
      const FrameMatches m = MatchFrames(ka, kb, o);
      ASSERT_TRUE(m.verified()) << method << " " << model;
      EXPECT_GE(static_cast<int>(m.matches.size()), 30) << method << " " << model;
      EXPECT_LE(static_cast<int>(m.matches.size()), m.tentative);
      int consistent = 0;
      for (const auto& [i, j] : m.matches)
        consistent += std::abs(ka.x[i] - shift - kb.x[j]) < 2.f && std::abs(ka.y[i] - kb.y[j]) < 2.f;
      EXPECT_GE(consistent, 0.95 * m.matches.size()) << method << " " << model;
    }
  }
}

TEST(Keypoints, UnrelatedImagesShareNoVerifiedMatches) {
  for (const std::string method : {"sift", "orb"}) {
    const KeypointOptions o = Method(method);
    const FrameKeypoints ka = Detect(Texture(260, 160, 4), {}, o), kb = Detect(Texture(260, 160, 5), {}, o);
    ASSERT_FALSE(ka.empty());
    ASSERT_FALSE(kb.empty());
    EXPECT_FALSE(MatchFrames(ka, kb, o).verified()) << method;
  }
}

TEST(Keypoints, GeometricVerificationRejectsAMisplacedCopy) {
  // b is a shifted view of a, except that a patch of a is pasted into b at a
  // place that contradicts the shift (its own place in b blanked out): its
  // descriptors match uniquely, its positions do not. The scene is a plane,
  // for which the fundamental matrix is not determined (any F = [e']x H
  // fits), so the homography checks it.
  const cv::Mat scene = Texture(400, 160, 6);
  const int width = 260, shift = 30;
  const cv::Mat a = View(scene, 0, width);
  cv::Mat b = View(scene, shift, width);
  const cv::Rect source(150, 40, 60, 60);                    // in a
  const cv::Rect own(source.x - shift, source.y, 60, 60);    // where b shows it
  b(own).setTo(cv::Scalar(128, 128, 128));
  const cv::Rect pasted(10, 90, 60, 60);
  b(pasted).setTo(cv::Scalar(128, 128, 128));
  a(source).copyTo(b(pasted));
  KeypointOptions unverified = Method("sift");
  unverified.model = VerificationModel::kNone;
  KeypointOptions verified = Method("sift");
  verified.model = VerificationModel::kHomography;
  const FrameKeypoints ka = Detect(a, {}, verified), kb = Detect(b, {}, verified);
  auto misplaced = [&](const FrameMatches& m) {
    int n = 0;
    for (const auto& [i, j] : m.matches)
      n += source.contains(cv::Point(ka.x[i], ka.y[i])) &&
           pasted.contains(cv::Point(static_cast<int>(kb.x[j]), static_cast<int>(kb.y[j])));
    return n;
  };
  const FrameMatches raw = MatchFrames(ka, kb, unverified), ransac = MatchFrames(ka, kb, verified);
  ASSERT_GE(misplaced(raw), 5);  // the copy is matched by descriptor ...
  ASSERT_TRUE(ransac.verified());
  EXPECT_EQ(misplaced(ransac), 0);  // ... and rejected by the geometry
}

TEST(Keypoints, LinkSegmentsJoinsTheSegmentsThatShareVerifiedMatches) {
  const cv::Mat scene = Texture(400, 160, 7);
  const int width = 260, shift = 40;
  const cv::Mat a = View(scene, 0, width), b = View(scene, shift, width);
  // Scene columns [0, 150) and [150, 400) are two objects; seen from b they
  // split at 110. Segment order is reversed in b.
  const std::vector<Segment> sa = Halves(a.size(), 150);
  const std::vector<Segment> halves_b = Halves(b.size(), 110);
  const std::vector<Segment> sb = {halves_b[1], halves_b[0]};
  const KeypointOptions o = Method("sift");
  const FrameKeypoints ka = Detect(a, sa, o), kb = Detect(b, sb, o);
  const FrameMatches m = MatchFrames(ka, kb, o);
  ASSERT_TRUE(m.verified());
  const std::vector<SegmentLink> links = LinkSegments(ka, kb, m, o);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_EQ(links[0].a, 0);
  EXPECT_EQ(links[0].b, 1);
  EXPECT_EQ(links[1].a, 1);
  EXPECT_EQ(links[1].b, 0);
  for (const SegmentLink& l : links) {
    EXPECT_GE(l.shared, o.min_shared);
    EXPECT_GT(l.score, 0.3);
    EXPECT_LE(l.score, 1.0);
  }
  // A threshold above what the pair shares removes its link.
  KeypointOptions strict = o;
  strict.min_shared = links[0].shared + 1;
  for (const SegmentLink& l : LinkSegments(ka, kb, m, strict)) EXPECT_NE(l.a, 0);
  EXPECT_TRUE(LinkSegments(ka, kb, FrameMatches{}, o).empty());
}

TEST(Keypoints, MatchFramesRefusesDescriptorsOfAnotherMethod) {
  const cv::Mat img = Texture(200, 120, 8);
  const FrameKeypoints orb = Detect(img, {}, Method("orb"));
  const FrameKeypoints sift = Detect(img, {}, Method("sift"));
  EXPECT_THROW(MatchFrames(orb, orb, Method("sift")), Error);
  EXPECT_THROW(MatchFrames(sift, orb, Method("orb")), Error);
  EXPECT_NO_THROW(MatchFrames(sift, sift, Method("rootsift")));
}

}  // namespace
}  // namespace robohop::keypoints
