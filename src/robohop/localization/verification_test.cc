// Keypoint verification of localization (verification.h, LocalizerOptions::verify_frames).
#include "robohop/localization/verification.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/keypoints/test_scenes.h"
#include "robohop/localization/localizer.h"

namespace robohop {
namespace {

using keypoints::testing::RectSegment;
using keypoints::testing::Texture;
using keypoints::testing::View;

keypoints::KeypointOptions Sift() {
  keypoints::KeypointOptions o;
  o.method = keypoints::KeypointMethod::kSift;
  return o;
}

// Four frames of four different textured walls, two segments each (left
// and right half); node descriptors are one-hot: frame f's halves get
// columns 2f and 2f + 1.
TopologicalMap FourWalls() {
  TopologicalMap map;
  map.descriptors = Matrix::Zero(8, 8);
  for (std::uint32_t f = 0; f < 4; ++f) {
    const cv::Mat wall = View(Texture(400, 160, 100 + f), 0, 260);
    const std::vector<Segment> segments = {RectSegment(wall.size(), {0, 0, 130, 160}),
                                           RectSegment(wall.size(), {130, 0, 130, 160})};
    map.frames.push_back({FrameId(f), "", 260, 160});
    map.keypoints.push_back(keypoints::Detect(wall, segments, Sift()));
    for (std::uint32_t k = 0; k < 2; ++k) {
      const std::uint32_t id = 2 * f + k;
      map.nodes.push_back({NodeId(id), FrameId(f), k, segments[k].centroid_x, segments[k].centroid_y});
      map.segments.push_back(segments[k]);
      map.descriptors(id, id) = 1.f;
    }
  }
  map.Validate();
  return map;
}

// A query seeing wall 3 from 20 px further right, whose three segments'
// descriptors point at frame 1 (two of them) and frame 3 (one): the vote
// says frame 1, the keypoints frame 3.
FrameObservation MisleadingQueryOfWall3() {
  const cv::Mat wall = Texture(400, 160, 103);  // wall 3, of which frame 3 shows columns 0-259
  FrameObservation q;
  q.image = View(wall, 20, 260);
  q.frame = {FrameId(0), "query.png", 260, 160};
  q.segments = {RectSegment(q.image.size(), {0, 0, 60, 160}), RectSegment(q.image.size(), {60, 0, 100, 160}),
                RectSegment(q.image.size(), {160, 0, 100, 160})};
  q.descriptors = Matrix::Zero(3, 8);
  q.descriptors(0, 2) = 1.f;  // frame 1, left
  q.descriptors(1, 3) = 1.f;  // frame 1, right
  q.descriptors(2, 7) = 1.f;  // frame 3, right
  q.keypoints = keypoints::Detect(q.image, q.segments, Sift());
  return q;
}

TEST(Verification, TopVotedFramesRanksByVotesThenSimilarity) {
  const std::vector<NodeMatch> m = {{0, NodeId(2), FrameId(1), 0.9f}, {1, NodeId(3), FrameId(1), 0.8f},
                                    {2, NodeId(7), FrameId(3), 0.99f}, {3, NodeId(0), FrameId(0), 0.5f}};
  EXPECT_EQ(TopVotedFrames(m, 2), (std::vector<FrameId>{FrameId(1), FrameId(3)}));
  EXPECT_EQ(TopVotedFrames(m, 10).size(), 3u);
  EXPECT_TRUE(TopVotedFrames({}, 3).empty());
}

TEST(Verification, TheKeypointsOverruleAMisleadingVote) {
  const TopologicalMap map = FourWalls();
  const FrameObservation q = MisleadingQueryOfWall3();
  const FrameVerification v = VerifyFrames(map, *q.keypoints, {FrameId(1), FrameId(3)}, Sift());
  ASSERT_TRUE(v.frame);
  EXPECT_EQ(*v.frame, FrameId(3));
  EXPECT_GE(v.inliers, Sift().min_inliers);
  // The query's left segments lie on the wall's left half (node 6), its
  // right one straddles the halves at 180..280 of the wall: mostly the right.
  ASSERT_FALSE(v.segment_nodes.empty());
  for (const auto& [segment, node] : v.segment_nodes) {
    EXPECT_EQ(map.nodes[node.value].frame, FrameId(3));
    if (segment == 0) {
      EXPECT_EQ(node, NodeId(6));
    }
  }
  // Among frames it does not show, none verifies.
  EXPECT_FALSE(VerifyFrames(map, *q.keypoints, {FrameId(0), FrameId(1)}, Sift()).frame);
  TopologicalMap without = map;
  without.keypoints.clear();
  EXPECT_THROW(VerifyFrames(without, *q.keypoints, {FrameId(3)}, Sift()), Error);
}

TEST(Verification, TheLocalizerVerifiesItsTopFramesWhenAsked) {
  const TopologicalMap map = FourWalls();
  LocalizerOptions o;
  o.layers = 0;
  o.match_threshold = 0.5f;
  o.keypoints = Sift();
  const QueryLocalization plain = Localizer(map, o).Localize({MisleadingQueryOfWall3()}).at(0);
  ASSERT_TRUE(plain.frame);
  EXPECT_EQ(*plain.frame, FrameId(1));  // the vote alone is misled
  EXPECT_EQ(plain.verified_matches, 0);
  o.verify_frames = 2;
  const QueryLocalization verified = Localizer(map, o).Localize({MisleadingQueryOfWall3()}).at(0);
  ASSERT_TRUE(verified.frame);
  EXPECT_EQ(*verified.frame, FrameId(3));
  EXPECT_GT(verified.verified_matches, 0);
  bool segment0_moved = false;
  for (const NodeMatch& m : verified.matches)
    if (m.query_segment == 0) segment0_moved = m.node == NodeId(6) && m.frame == FrameId(3);
  EXPECT_TRUE(segment0_moved);
  // Verification needs keypoints in the map and a keypoint method.
  TopologicalMap without = map;
  without.keypoints.clear();
  EXPECT_THROW(Localizer(without, o), Error);
  o.keypoints.method = keypoints::KeypointMethod::kNone;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("verify_frames"), std::string::npos);
}

}  // namespace
}  // namespace robohop
