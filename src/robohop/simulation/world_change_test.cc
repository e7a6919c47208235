// Changed worlds (WorldOptions::change, limitation (b)): the same world with
// a seeded fraction of its objects moved, removed or replaced, and the teach
// route driven again in it.
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::simulation {
namespace {

WorldOptions Options(std::uint32_t seed, double change, std::uint32_t change_seed = 1) {
  WorldOptions o;
  o.seed = seed;
  o.change = change;
  o.change_seed = change_seed;
  return o;
}

bool SameObject(const SimObject& a, const SimObject& b) {
  return a.instance_id == b.instance_id && a.category == b.category && a.center == b.center &&
         a.half_extent == b.half_extent && a.cylinder == b.cylinder && a.bottom == b.bottom && a.top == b.top &&
         a.blocks_motion == b.blocks_motion;
}

TEST(WorldChange, ZeroIsTheIdenticalWorld) {
  const World a = World::Generate(Options(3, 0));
  const World b = World::Generate(Options(3, 0, 7));
  EXPECT_TRUE(b.changes().empty());
  ASSERT_EQ(a.objects().size(), b.objects().size());
  for (std::size_t i = 0; i < a.objects().size(); ++i) EXPECT_TRUE(SameObject(a.objects()[i], b.objects()[i]));
  const TeachRun ra = PlanTeachRun(a, TeachOptions{}), rb = PlanTeachRun(b, TeachOptions{});
  ASSERT_EQ(ra.poses.size(), rb.poses.size());
  Renderer render_a(a, CameraOptions{}), render_b(b, CameraOptions{});
  for (std::size_t k = 0; k < ra.poses.size(); k += 7) {
    EXPECT_EQ(ra.poses[k].x, rb.poses[k].x);
    const cv::Mat ia = render_a.Render(ra.poses[k]).bgr.clone();
    EXPECT_EQ(cv::norm(ia, render_b.Render(rb.poses[k]).bgr, cv::NORM_INF), 0) << "pose " << k;
  }
}

TEST(WorldChange, ChangesTheFractionOfObjectsEachMovedRemovedOrReplaced) {
  std::map<ObjectChange::Kind, int> kinds;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const World before = World::Generate(Options(seed, 0));
    const World after = World::Generate(Options(seed, 0.3, 5));
    const std::size_t n = before.objects().size();
    ASSERT_EQ(after.changes().size(), static_cast<std::size_t>(std::lround(0.3 * n))) << "seed " << seed;
    std::set<int> changed;
    for (const ObjectChange& c : after.changes()) {
      ++kinds[c.kind];
      EXPECT_TRUE(changed.insert(c.instance_id).second) << "an object changed twice";
      const SimObject* old = before.FindObject(c.instance_id);
      ASSERT_NE(old, nullptr);
      const SimObject* now = after.FindObject(c.instance_id);
      switch (c.kind) {
        case ObjectChange::Kind::kMoved:
          ASSERT_NE(now, nullptr) << "a moved object keeps its id";
          EXPECT_EQ(now->category, old->category);
          EXPECT_EQ(after.LookOf(c.instance_id).colour, before.LookOf(c.instance_id).colour);
          EXPECT_GT(cv::norm(now->center - old->center), 1.0);
          EXPECT_EQ(c.new_instance_id, 0);
          break;
        case ObjectChange::Kind::kRemoved:
          EXPECT_EQ(now, nullptr);
          EXPECT_THROW(after.CategoryOf(c.instance_id), Error);
          break;
        case ObjectChange::Kind::kReplaced: {
          EXPECT_EQ(now, nullptr);
          const SimObject* in_place = after.FindObject(c.new_instance_id);
          ASSERT_NE(in_place, nullptr);
          EXPECT_GT(c.new_instance_id, c.instance_id);
          EXPECT_EQ(in_place->center, old->center);  // where the old one stood
          EXPECT_LE(in_place->half_extent.x, old->half_extent.x + 1e-12);
          EXPECT_LE(in_place->half_extent.y, old->half_extent.y + 1e-12);
          EXPECT_EQ(in_place->blocks_motion, old->blocks_motion);
          if (old->category == "painting") EXPECT_NE(after.LookOf(c.new_instance_id).colour, cv::Vec3b());
          else EXPECT_NE(in_place->category, old->category);
          break;
        }
      }
    }
    // Everything else is where it was, with its id.
    for (const SimObject& o : before.objects())
      if (!changed.count(o.instance_id)) {
        const SimObject* same = after.FindObject(o.instance_id);
        ASSERT_NE(same, nullptr);
        EXPECT_TRUE(SameObject(o, *same));
      }
    int removed = 0, replaced = 0;
    for (const ObjectChange& c : after.changes())
      removed += c.kind == ObjectChange::Kind::kRemoved, replaced += c.kind == ObjectChange::Kind::kReplaced;
    EXPECT_EQ(after.objects().size(), n - removed);
    // Walls stay: the same ids and categories below the objects'.
    EXPECT_EQ(after.walls().size(), before.walls().size());
  }
  EXPECT_GT(kinds[ObjectChange::Kind::kMoved], 0);
  EXPECT_GT(kinds[ObjectChange::Kind::kRemoved], 0);
  EXPECT_GT(kinds[ObjectChange::Kind::kReplaced], 0);
}

TEST(WorldChange, DeterministicPerSeedAndTheChangeSeedChoosesWhat) {
  const World a = World::Generate(Options(4, 0.3, 2)), b = World::Generate(Options(4, 0.3, 2));
  ASSERT_EQ(a.objects().size(), b.objects().size());
  for (std::size_t i = 0; i < a.objects().size(); ++i) EXPECT_TRUE(SameObject(a.objects()[i], b.objects()[i]));
  ASSERT_EQ(a.changes().size(), b.changes().size());
  for (std::size_t i = 0; i < a.changes().size(); ++i) {
    EXPECT_EQ(a.changes()[i].instance_id, b.changes()[i].instance_id);
    EXPECT_EQ(a.changes()[i].kind, b.changes()[i].kind);
  }
  const World c = World::Generate(Options(4, 0.3, 3));
  std::set<int> ids_a, ids_c;
  for (const ObjectChange& x : a.changes()) ids_a.insert(x.instance_id);
  for (const ObjectChange& x : c.changes()) ids_c.insert(x.instance_id);
  EXPECT_NE(ids_a, ids_c);
  EXPECT_EQ(World::Generate(Options(4, 1.0)).changes().size(), World::Generate(Options(4, 0)).objects().size());
  std::string error;
  EXPECT_FALSE(Options(4, 1.5).IsValid(&error));
  EXPECT_EQ(error, "change must be in [0, 1], got 1.5");
  EXPECT_STREQ(ObjectChangeName(ObjectChange::Kind::kReplaced), "replaced");
}

// The robot drives the unchanged world's route again: the same waypoints
// (moved off an object that now stands there), every pose and every stretch
// between two poses free for the robot in the changed world.
TEST(WorldChange, TheTeachRouteIsDrivenAgainInTheChangedWorld) {
  bool some_view_differs = false;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const World before = World::Generate(Options(seed, 0));
    const World after = World::Generate(Options(seed, 0.3, 1));
    const TeachOptions options;
    const TeachRun original = PlanTeachRun(before, options);
    const TeachRun run = PlanTeachRun(after, options);
    ASSERT_GE(run.poses.size(), 20u);
    ASSERT_EQ(run.waypoints.size(), original.waypoints.size()) << "seed " << seed;
    for (std::size_t w = 0; w < run.waypoints.size(); ++w)
      EXPECT_LE(cv::norm(run.waypoints[w] - original.waypoints[w]), 3.0) << "seed " << seed;
    for (std::size_t k = 0; k < run.poses.size(); ++k) {
      const Pose2D& p = run.poses[k];
      EXPECT_TRUE(after.IsFree(p.x, p.y, options.robot_radius)) << "seed " << seed << " pose " << k;
      if (k == 0) continue;
      const Pose2D& q = run.poses[k - 1];
      for (int s = 1; s < 10; ++s)
        EXPECT_TRUE(after.IsFree(q.x + (p.x - q.x) * s / 10, q.y + (p.y - q.y) * s / 10, options.robot_radius))
            << "seed " << seed << " between poses " << k - 1 << " and " << k;
    }
    // The unicycle drives it: turning to each next pose, then straight to it.
    RobotOptions robot;
    robot.radius = options.robot_radius;
    robot.dt = 0.5;
    Pose2D at = run.poses.front();
    int collisions = 0;
    for (std::size_t k = 1; k < run.poses.size(); ++k) {
      const double dx = run.poses[k].x - at.x, dy = run.poses[k].y - at.y, d = std::hypot(dx, dy);
      if (d < 1e-9) continue;
      at.yaw = std::atan2(dy, dx);
      const StepResult r = StepUnicycle(after, at, d / robot.dt, 0, RobotOptions{robot.radius, robot.dt, 1e3, 1e3});
      collisions += r.collided;
      at = r.pose;
    }
    EXPECT_EQ(collisions, 0) << "seed " << seed;
    Renderer render_before(before, CameraOptions{}), render_after(after, CameraOptions{});
    for (std::size_t k = 0; k < std::min(run.poses.size(), original.poses.size()) && !some_view_differs; ++k) {
      const cv::Mat ids = render_before.Render(original.poses[k]).instance_ids.clone();
      some_view_differs = cv::norm(ids, render_after.Render(original.poses[k]).instance_ids, cv::NORM_INF) > 0;
    }
  }
  EXPECT_TRUE(some_view_differs);
}

TEST(WorldChange, LayoutObjectIdsMustIncreaseAboveTheWalls) {
  World::Layout layout;
  layout.rooms = {cv::Rect2d(0, 0, 5, 5)};
  SimObject o;
  o.category = "crate";
  o.center = {2, 2};
  o.half_extent = {0.3, 0.3};
  layout.objects = {o, o};
  layout.objects[1].center = {4, 4};
  layout.object_ids = {20, 9};
  EXPECT_THROW(World::FromLayout(layout), Error);
  layout.object_ids = {9, 20};
  const World w = World::FromLayout(layout);
  EXPECT_EQ(w.objects()[1].instance_id, 20);
  EXPECT_EQ(w.CategoryOf(20), "crate");
  EXPECT_THROW(w.CategoryOf(10), Error);
}

}  // namespace
}  // namespace robohop::simulation
