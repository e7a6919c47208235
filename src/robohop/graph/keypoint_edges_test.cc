// Inter-image edges by keypoint association (GraphOptions::association).
#include <set>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/graph/edges.h"
#include "robohop/keypoints/test_scenes.h"

namespace robohop {
namespace {

using Pair = std::pair<std::uint32_t, std::uint32_t>;

using keypoints::testing::Texture;

Segment Strip(cv::Size size, int x0, int x1) {
  return keypoints::testing::RectSegment(size, {x0, 0, x1 - x0, size.height});
}

// Three views of one textured wall, 30 px apart; the wall is two objects, A
// (scene columns [0, 200)) and B (the rest), each a segment of every view:
// nodes 2t (A) and 2t + 1 (B). The descriptors lie: A and B swap their
// descriptor between even and odd frames, so Eq. 1 joins A with B across
// frames of different parity, while the keypoints see the same wall.
TopologicalMap SwappedDescriptorMap() {
  const cv::Mat scene = Texture(400, 160, 11, 500);
  const int width = 260;
  const keypoints::KeypointOptions kp = [] {
    keypoints::KeypointOptions o;
    o.method = keypoints::KeypointMethod::kSift;
    return o;
  }();
  TopologicalMap map;
  map.descriptors = Matrix::Zero(6, 2);
  for (std::uint32_t t = 0; t < 3; ++t) {
    const int x0 = 30 * static_cast<int>(t);
    const cv::Mat view = scene(cv::Rect(x0, 0, width, scene.rows)).clone();
    map.frames.push_back({FrameId(t), "", width, scene.rows});
    std::vector<Segment> segments = {Strip(view.size(), 0, 200 - x0), Strip(view.size(), 200 - x0, width)};
    map.keypoints.push_back(keypoints::Detect(view, segments, kp));
    for (std::uint32_t k = 0; k < 2; ++k) {
      const std::uint32_t id = 2 * t + k;
      map.nodes.push_back({NodeId(id), FrameId(t), k, segments[k].centroid_x, segments[k].centroid_y});
      map.segments.push_back(std::move(segments[k]));
      map.descriptors(id, (k + t) % 2) = 1.f;
    }
  }
  map.Validate();
  return map;
}

std::set<Pair> Pairs(const std::vector<Edge>& edges) {
  std::set<Pair> out;
  for (const Edge& e : edges) {
    EXPECT_EQ(e.type, EdgeType::kInter);
    out.insert({e.source.value, e.target.value});
  }
  return out;
}

std::set<Pair> Edges(const TopologicalMap& map, Association association, bool fallback) {
  GraphOptions g;
  g.inter_window = 2;
  g.association = association;
  g.fallback_edge = fallback;
  keypoints::KeypointOptions kp;
  kp.method = keypoints::KeypointMethod::kSift;
  return Pairs(BuildInterEdges(map, g, FrameId(0), kp));
}

TEST(KeypointEdges, EachAssociationModeJoinsWhatItShould) {
  const TopologicalMap map = SwappedDescriptorMap();
  // Eq. 1: right within a parity (0-2), wrong across (0-1, 1-2).
  const std::set<Pair> descriptor = {{0, 3}, {1, 2}, {0, 4}, {1, 5}, {2, 5}, {3, 4}};
  // Keypoints: A with A and B with B in every pair.
  const std::set<Pair> keypoints = {{0, 2}, {1, 3}, {0, 4}, {1, 5}, {2, 4}, {3, 5}};
  EXPECT_EQ(Edges(map, Association::kDescriptor, false), descriptor);
  EXPECT_EQ(Edges(map, Association::kKeypoints, false), keypoints);
  std::set<Pair> either = descriptor;
  either.insert(keypoints.begin(), keypoints.end());
  EXPECT_EQ(Edges(map, Association::kEither, false), either);
  EXPECT_EQ(Edges(map, Association::kBoth, false), (std::set<Pair>{{0, 4}, {1, 5}}));
  // With the fallback, consecutive frames left without an edge keep their
  // best descriptor pair (here the first argmax, A_t -> B_t+1).
  EXPECT_EQ(Edges(map, Association::kBoth, true), (std::set<Pair>{{0, 4}, {1, 5}, {0, 3}, {2, 5}}));
  // Keypoint edges carry the descriptor similarity.
  GraphOptions g;
  g.association = Association::kKeypoints;
  keypoints::KeypointOptions kp;
  kp.method = keypoints::KeypointMethod::kSift;
  for (const Edge& e : BuildInterEdges(map, g, FrameId(0), kp))
    EXPECT_FLOAT_EQ(e.similarity, map.descriptors.row(e.source.value).dot(map.descriptors.row(e.target.value)));
}

TEST(KeypointEdges, KeypointAssociationNeedsKeypoints) {
  TopologicalMap map = SwappedDescriptorMap();
  GraphOptions g;
  g.association = Association::kKeypoints;
  EXPECT_THROW(BuildInterEdges(map, g), Error);  // no keypoint method
  keypoints::KeypointOptions kp;
  kp.method = keypoints::KeypointMethod::kSift;
  map.keypoints.clear();
  try {
    BuildInterEdges(map, g, FrameId(0), kp);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--keypoints"), std::string::npos) << e.what();
  }
  g.association = Association::kDescriptor;
  EXPECT_NO_THROW(BuildInterEdges(map, g));
}

TEST(KeypointEdges, AssociationNamesRoundTrip) {
  for (Association a : {Association::kDescriptor, Association::kKeypoints, Association::kEither, Association::kBoth})
    EXPECT_EQ(ParseAssociation(AssociationName(a)), a);
  try {
    ParseAssociation("sift", "--association");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--association: descriptor, keypoints, either or both, got 'sift'");
  }
}

}  // namespace
}  // namespace robohop
