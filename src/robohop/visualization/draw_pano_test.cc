#include "robohop/visualization/draw_pano.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

// Four views at yaw 0, 90, 180, 270 (fov 100) of a black 512 x 256
// panorama; frame 0's segment is a box at the image centre, which lies on
// the panorama's seam (longitude 0); frame 1's segment is at its centre
// (longitude 90).
class PanoPlanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    PanoSplitOptions o;
    o.frames = 4;
    o.fov_deg = 100;
    o.width = 160;
    o.height = 120;
    views_ = PanoViews(o);
    for (int f = 0; f < 4; ++f) {
      testing::AddFrame(map_, {160, 120});
      nodes_.push_back(testing::AddRect(map_, {60, 40, 40, 40}));
      testing::AddRect(map_, {0, 0, 30, 30});
    }
    testing::FinishMap(map_);
    plan_.status = PlanResult::Status::kFound;
    plan_.nodes = {nodes_[0], nodes_[1]};
    plan_.edges = {{EdgeType::kIntra, 1}};
    plan_.cost = 1;
    plan_.tracks = {{0, 0}, {1, 1}};
  }
  bool Touched(const cv::Mat& img, double lon, double lat) const {
    const cv::Point2d p = LonLatToPanoPixel({lon, lat}, img.size());
    const cv::Vec3b c = img.at<cv::Vec3b>(int(p.y), std::min(img.cols - 1, int(p.x)));
    return std::abs(c[0] - 10) + std::abs(c[1] - 10) + std::abs(c[2] - 10) > 12;
  }
  TopologicalMap map_;
  std::vector<NodeId> nodes_;
  std::vector<PanoView> views_;
  PlanResult plan_;
  cv::Mat pano_ = cv::Mat::zeros(256, 512, CV_8UC3);
};

TEST_F(PanoPlanTest, SegmentsWrapAroundTheSeam) {
  const cv::Mat img = DrawPanoPlan(map_, plan_, pano_, views_, "Intra-DT");
  ASSERT_EQ(img.size(), cv::Size(kPanoPlanMinWidth, kPanoPlanMinWidth / 2));
  // Frame 0's segment spans longitudes about -7..7 degrees: it shows at both
  // ends of the panorama.
  EXPECT_TRUE(Touched(img, 2, -3));
  EXPECT_TRUE(Touched(img, 358, -3));
  EXPECT_TRUE(Touched(img, 90, -3));
  // Nothing of the plan reaches longitude 200 (fields of view: -50..140).
  EXPECT_FALSE(Touched(img, 200, -3));
  EXPECT_FALSE(Touched(img, 200, -20));
  // The dashed field of view of frame 0 passes through longitude -50 at the
  // horizon somewhere near lat 0 (a dash or a gap: look along a few pixels).
  bool dash = false;
  for (double lat = -6; lat <= 6; lat += 0.5) dash = dash || Touched(img, 310, lat);
  EXPECT_TRUE(dash);
}

TEST_F(PanoPlanTest, UnreachablePlanAndBadViews) {
  PlanResult none;
  const cv::Mat img = DrawPanoPlan(map_, none, pano_, views_);
  EXPECT_EQ(img.cols, kPanoPlanMinWidth);
  EXPECT_FALSE(Touched(img, 90, -3));
  views_.pop_back();
  EXPECT_THROW(DrawPanoPlan(map_, plan_, pano_, views_), Error);
  EXPECT_THROW(DrawPanoPlan(map_, plan_, cv::Mat(), PanoViews({.frames = 4})), Error);
}

}  // namespace
}  // namespace robohop
