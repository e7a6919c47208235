#include "robohop/visualization/draw_navigation.h"

#include <gtest/gtest.h>

#include "robohop/core/rle.h"

namespace robohop {
namespace {

navigation::Observation TwoSquares() {
  navigation::Observation obs;
  obs.image_size = {80, 60};
  for (int x : {10, 50}) {
    cv::Mat m = cv::Mat::zeros(60, 80, CV_8U);
    m(cv::Rect(x, 20, 20, 20)).setTo(255);
    obs.segments.push_back(MakeSegment(EncodeMask(m)));
  }
  return obs;
}

TEST(DrawNavigationFrame, ColoursMatchesByPathLengthAndRingsTheGoal) {
  const cv::Mat grey(60, 80, CV_8UC3, cv::Scalar(128, 128, 128));
  const navigation::Observation obs = TwoSquares();
  navigation::Command cmd;
  cmd.state = navigation::ControlState::kMove;
  navigation::SegmentMatch near, far;
  near.segment = 0, near.node = NodeId(7), near.path_length = 0;
  far.segment = 1, far.node = NodeId(9), far.path_length = 10;
  cmd.matches = {near, far};
  const cv::Mat out = DrawNavigationFrame(grey, obs, cmd, 10, {NodeId(7)});
  ASSERT_EQ(out.size(), grey.size());
  const cv::Vec3b n = out.at<cv::Vec3b>(25, 15), f = out.at<cv::Vec3b>(25, 55);
  EXPECT_GT(n[1], n[2]);  // near the goal: green
  EXPECT_GT(f[2], f[1]);  // far: red
  // The goal's ring (radius 12 around (19.5, 29.5)) is drawn in white/magenta;
  // the other match has none.
  const cv::Vec3b ring = out.at<cv::Vec3b>(29, 19 + 12);
  EXPECT_GT(ring[0], 200);
  const cv::Vec3b no_ring = out.at<cv::Vec3b>(29, 59 + 12);
  EXPECT_LT(no_ring[0], 200);
}

}  // namespace
}  // namespace robohop
