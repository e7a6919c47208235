// The renderer on hand-built scenes: instance ids at the pixels the pinhole
// model predicts, occlusion, depth along the optical axis, determinism.
#include <cmath>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_test_scenes.h"

namespace robohop::simulation {
namespace {

using testing::Box;
using testing::Cylinder;
using testing::OneRoom;

// Camera 320x240, hfov 90 deg: f = 160, principal point (160, 120).
CameraOptions Camera90() {
  CameraOptions c;
  c.hfov_deg = 90;
  return c;
}

// First row whose centre is at or below image height y.
int FirstRow(double y) { return static_cast<int>(std::ceil(y - 0.5)); }

// Room [0, 10] x [-5, 5]; camera at (1, 0) looking along +x.
struct Scene {
  World world = OneRoom(0, -5, 10, 10,
                        {Box("crate", 5, 0, 0.5, 0.5, 0, 1.5),       // near, straight ahead
                         Box("shelf", 8, 0, 0.3, 0.3, 0, 2.5),       // far, behind it, taller
                         Box("table", 4, 3, 0.5, 0.5, 0, 0.5)});     // low, to the left
  Pose2D pose{1, 0, 0};
  int Id(int k) const { return world.objects()[static_cast<std::size_t>(k)].instance_id; }
};

TEST(Render, DefaultsAreValidAndBadCameraIsRejected) {
  std::string error;
  EXPECT_TRUE(CameraOptions{}.IsValid(&error)) << error;
  CameraOptions bad;
  bad.hfov_deg = 175;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("hfov"), std::string::npos);
  const Scene s;
  EXPECT_THROW(Renderer(s.world, bad), Error);
}

TEST(Render, ObjectStraightAheadFillsPredictedRowsAndColumns) {
  const Scene s;
  Renderer renderer(s.world, Camera90());
  ASSERT_DOUBLE_EQ(renderer.focal(), 160.0);
  const RenderedFrame& f = renderer.Render(s.pose);
  const double t = 3.5, h = 1.0;  // front face x = 4.5
  const int top = FirstRow(120 - 160 * (1.5 - h) / t);
  const int bottom = FirstRow(120 + 160 * h / t);  // exclusive
  const int near = s.Id(0);
  for (int row = top; row < bottom; ++row) {
    EXPECT_EQ(f.instance_ids.at<int>(row, 160), near) << "row " << row;
    EXPECT_NEAR(f.depth.at<float>(row, 160), t, 1e-4);
  }
  EXPECT_NE(f.instance_ids.at<int>(bottom, 160), near);
  EXPECT_EQ(f.instance_ids.at<int>(bottom, 160), 1);  // floor right below
  // Columns: the face spans lateral offsets [-0.5, 0.5] at depth 3.5.
  const int first_col = FirstRow(160 - 160 * 0.5 / t), end_col = FirstRow(160 + 160 * 0.5 / t);
  EXPECT_EQ(f.instance_ids.at<int>(130, first_col), near);
  EXPECT_NE(f.instance_ids.at<int>(130, first_col - 1), near);
  EXPECT_EQ(f.instance_ids.at<int>(130, end_col - 1), near);
  EXPECT_NE(f.instance_ids.at<int>(130, end_col), near);
}

TEST(Render, NearObjectHidesFarOneWhichShowsAboveIt) {
  const Scene s;
  Renderer renderer(s.world, Camera90());
  const RenderedFrame& f = renderer.Render(s.pose);
  const int near_top = FirstRow(120 - 160 * 0.5 / 3.5);
  const int far_top = FirstRow(120 - 160 * 1.5 / 6.7);  // far front face x = 7.7
  ASSERT_LT(far_top + 2, near_top);
  EXPECT_EQ(f.instance_ids.at<int>(near_top - 1, 160), s.Id(1));
  EXPECT_EQ(f.instance_ids.at<int>(far_top + 1, 160), s.Id(1));
  EXPECT_NEAR(f.depth.at<float>(far_top + 1, 160), 6.7, 1e-4);
  EXPECT_EQ(f.instance_ids.at<int>(near_top + 1, 160), s.Id(0));  // hides the far one
  // Above the far shelf (2.5 m at 6.7 m) the ceiling shows: the wall's top
  // (2.6 m at 9 m) projects lower.
  EXPECT_EQ(s.world.CategoryOf(f.instance_ids.at<int>(far_top - 1, 160)), "ceiling");
}

TEST(Render, FloorCeilingAndWallDepthsMatchTheGeometry) {
  const World world = OneRoom(0, -5, 10, 10, {});
  Renderer renderer(world, Camera90());
  const RenderedFrame& f = renderer.Render({1, 0, 0});
  // Floor at the bottom row: depth h f / (row centre - cy).
  EXPECT_EQ(f.instance_ids.at<int>(239, 160), 1);
  EXPECT_NEAR(f.depth.at<float>(239, 160), 1.0 * 160 / 119.5, 1e-4);
  EXPECT_EQ(world.CategoryOf(f.instance_ids.at<int>(0, 160)), "ceiling");
  EXPECT_NEAR(f.depth.at<float>(0, 160), 1.6 * 160 / 119.5, 1e-4);
  // The facing wall x = 10 is at depth 9 along the optical axis in every
  // column that sees it.
  for (int col : {100, 160, 220}) {
    EXPECT_EQ(world.CategoryOf(f.instance_ids.at<int>(120, col)), "wall");
    EXPECT_NEAR(f.depth.at<float>(120, col), 9.0, 1e-4);
  }
  EXPECT_EQ(f.instance_ids.at<int>(120, 100), f.instance_ids.at<int>(120, 220));
  // A side wall (y = 5, to the left) has another id.
  EXPECT_NE(f.instance_ids.at<int>(120, 0), f.instance_ids.at<int>(120, 160));
}

TEST(Render, LowObjectShowsItsTopFace) {
  // Table top 0.5 m, camera 1 m: seen from above between depths 3.5 and 4.5.
  const World world = OneRoom(0, -5, 10, 10, {Box("table", 5, 0, 0.5, 0.5, 0, 0.5)});
  Renderer renderer(world, Camera90());
  const RenderedFrame& f = renderer.Render({1, 0, 0});
  const int id = world.objects()[0].instance_id;
  const int top_face_first = FirstRow(120 + 160 * 0.5 / 4.5);
  const int front_first = FirstRow(120 + 160 * 0.5 / 3.5);
  ASSERT_LT(top_face_first + 1, front_first);
  EXPECT_NE(f.instance_ids.at<int>(top_face_first - 1, 160), id);
  for (int row = top_face_first; row < front_first; ++row) {
    EXPECT_EQ(f.instance_ids.at<int>(row, 160), id);
    EXPECT_NEAR(f.depth.at<float>(row, 160), 160 * 0.5 / (row + 0.5 - 120), 1e-3);
  }
  EXPECT_NEAR(f.depth.at<float>(front_first, 160), 3.5, 1e-4);
}

TEST(Render, CylinderDepthAndRaisedObjectGap) {
  const World world = OneRoom(0, -5, 10, 10,
                              {Cylinder("plant", 5, 0, 0.4, 1.2), Box("tv", 5, 2, 0.5, 0.1, 0.5, 1.2)});
  Renderer renderer(world, Camera90());
  const RenderedFrame& f = renderer.Render({1, 0, 0});
  EXPECT_EQ(f.instance_ids.at<int>(130, 160), world.objects()[0].instance_id);
  EXPECT_NEAR(f.depth.at<float>(130, 160), 3.6, 2e-3);  // 4 - r, ray nearly axial
  // The tv hangs 0.5-1.2 m high at lateral 2 m, depth 3.9: below its bottom
  // edge the floor/wall beyond shows, not the tv.
  const int col = FirstRow(160 - 160 * 2.0 / 3.9);
  const int bottom = FirstRow(120 + 160 * 0.5 / 3.9);
  EXPECT_EQ(f.instance_ids.at<int>(bottom - 1, col), world.objects()[1].instance_id);
  EXPECT_NE(f.instance_ids.at<int>(bottom + 1, col), world.objects()[1].instance_id);
}

TEST(Render, PaintingHangsOnTheFacingWall) {
  SimObject painting = Box("painting", 9.98, 0, 0.02, 0.5, 1.1, 1.7);
  painting.blocks_motion = false;
  const World world = OneRoom(0, -5, 10, 10, {painting});
  Renderer renderer(world, Camera90());
  const RenderedFrame& f = renderer.Render({1, 0, 0});
  const int id = world.objects()[0].instance_id;
  const double t = 8.96;  // front face x = 9.96
  const int top = FirstRow(120 - 160 * 0.7 / t), bottom = FirstRow(120 - 160 * 0.1 / t);
  for (int row = top; row < bottom; ++row) {
    EXPECT_EQ(f.instance_ids.at<int>(row, 160), id) << row;
    EXPECT_NEAR(f.depth.at<float>(row, 160), t, 1e-4);
  }
  EXPECT_EQ(world.CategoryOf(f.instance_ids.at<int>(bottom, 160)), "wall");  // below it
  EXPECT_EQ(world.CategoryOf(f.instance_ids.at<int>(top - 1, 160)), "wall");  // above it
  EXPECT_TRUE(world.IsFree(9.78, 0, 0.2));  // 0.18 m from it: paintings do not block
}

TEST(Render, SameSeedSameImagesDifferentSeedDifferent) {
  WorldOptions options;
  const World a = World::Generate(options), b = World::Generate(options);
  options.seed = 2;
  const World c = World::Generate(options);
  const Pose2D pose{a.rooms()[0].x + 1, a.rooms()[0].y + 1, 0.7};
  Renderer ra(a, CameraOptions{}), rb(b, CameraOptions{}), rc(c, CameraOptions{});
  const RenderedFrame& fa = ra.Render(pose);
  const RenderedFrame& fb = rb.Render(pose);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(cv::countNonZero(fa.instance_ids != fb.instance_ids), 0);
  const Pose2D pose_c{c.rooms()[0].x + 1, c.rooms()[0].y + 1, 0.7};
  EXPECT_GT(cv::norm(fa.bgr, rc.Render(pose_c).bgr, cv::NORM_L1), 0);
  // Rendering again from the same pose gives the same frame.
  const cv::Mat first = fa.bgr.clone();
  EXPECT_EQ(cv::norm(first, ra.Render(pose).bgr, cv::NORM_INF), 0);
}

TEST(Render, ObjectsHaveDistinctLooks) {
  const World world = World::Generate(WorldOptions{});
  int distinct = 0;
  for (std::size_t i = 0; i < world.objects().size(); ++i) {
    bool unique = true;
    for (std::size_t j = 0; j < world.objects().size(); ++j) {
      if (i == j) continue;
      const auto& a = world.LookOf(world.objects()[i].instance_id);
      const auto& b = world.LookOf(world.objects()[j].instance_id);
      if (a.colour == b.colour && a.pattern == b.pattern) unique = false;
    }
    distinct += unique;
  }
  EXPECT_GE(distinct, static_cast<int>(world.objects().size()) / 2);
}

}  // namespace
}  // namespace robohop::simulation
