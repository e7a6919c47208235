// Generated and hand-built worlds: options, object counts and categories,
// ids, walls derived from free space, non-overlapping placement.
#include <map>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_test_scenes.h"

namespace robohop::simulation {
namespace {

// The simulator's options are declared once (core/fields.h): the names the
// front ends derive, and IsValid's ranges at both ends of each as before.
TEST(World, OptionsDeclareEveryFieldWithTodaysRanges) {
  EXPECT_EQ(fields::Names<WorldOptions>(),
            (std::vector<std::string>{"seed", "rooms", "min_objects", "max_objects", "cell_size", "change",
                                      "change_seed"}));
  EXPECT_EQ(fields::Names<CameraOptions>(), (std::vector<std::string>{"width", "height", "hfov_deg", "height_m"}));
  EXPECT_EQ(fields::Names<RobotOptions>(), (std::vector<std::string>{"radius", "dt", "max_v", "max_omega"}));
  EXPECT_EQ(fields::Names<TeachOptions>(), (std::vector<std::string>{"waypoints", "step_m", "robot_radius"}));
  auto valid = [](auto options, auto set) {
    set(options);
    std::string error;
    return options.IsValid(&error);
  };
  EXPECT_TRUE(valid(WorldOptions{}, [](auto& o) { o.rooms = 16; }));
  EXPECT_FALSE(valid(WorldOptions{}, [](auto& o) { o.rooms = 17; }));
  EXPECT_TRUE(valid(WorldOptions{}, [](auto& o) { o.min_objects = o.max_objects = 200; }));
  EXPECT_FALSE(valid(WorldOptions{}, [](auto& o) { o.max_objects = 201; }));
  EXPECT_FALSE(valid(WorldOptions{}, [](auto& o) { o.min_objects = 0; }));
  EXPECT_TRUE(valid(WorldOptions{}, [](auto& o) { o.cell_size = 0.01; }));
  EXPECT_FALSE(valid(WorldOptions{}, [](auto& o) { o.cell_size = 0.51; }));
  EXPECT_TRUE(valid(CameraOptions{}, [](auto& o) { o.width = 16, o.height = 4096; }));
  EXPECT_FALSE(valid(CameraOptions{}, [](auto& o) { o.height = 15; }));
  EXPECT_FALSE(valid(CameraOptions{}, [](auto& o) { o.hfov_deg = 170; }));
  EXPECT_FALSE(valid(CameraOptions{}, [](auto& o) { o.hfov_deg = 1; }));
  EXPECT_TRUE(valid(CameraOptions{}, [](auto& o) { o.height_m = World::kWallHeight - 0.01; }));
  EXPECT_FALSE(valid(CameraOptions{}, [](auto& o) { o.height_m = World::kWallHeight; }));
  EXPECT_FALSE(valid(CameraOptions{}, [](auto& o) { o.height_m = 0; }));
  EXPECT_TRUE(valid(RobotOptions{}, [](auto& o) { o.radius = 1, o.dt = 10, o.max_v = 0, o.max_omega = 0; }));
  EXPECT_FALSE(valid(RobotOptions{}, [](auto& o) { o.radius = 0; }));
  EXPECT_FALSE(valid(RobotOptions{}, [](auto& o) { o.dt = 10.5; }));
  EXPECT_FALSE(valid(RobotOptions{}, [](auto& o) { o.max_v = -0.1; }));
  EXPECT_FALSE(valid(RobotOptions{}, [](auto& o) { o.max_omega = std::numeric_limits<double>::infinity(); }));
  EXPECT_TRUE(valid(TeachOptions{}, [](auto& o) { o.waypoints = 64, o.step_m = 5, o.robot_radius = 1; }));
  EXPECT_FALSE(valid(TeachOptions{}, [](auto& o) { o.waypoints = 1; }));
  EXPECT_FALSE(valid(TeachOptions{}, [](auto& o) { o.step_m = 0; }));
  std::string error;
  CameraOptions camera;
  camera.width = 8;
  EXPECT_FALSE(camera.IsValid(&error));
  EXPECT_EQ(error, "camera width must be in [16, 4096], got 8");
}

TEST(World, DefaultOptionsAreValidAndBadOnesNamed) {
  std::string error;
  EXPECT_TRUE(WorldOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(RobotOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(TeachOptions{}.IsValid(&error)) << error;
  WorldOptions bad;
  bad.rooms = 0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("rooms"), std::string::npos);
  bad = WorldOptions{};
  bad.max_objects = 10;  // under min_objects
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("max_objects"), std::string::npos);
  try {
    World::Generate(bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_objects"), std::string::npos) << e.what();
  }
}

TEST(World, GeneratedWorldsHave20To60ObjectsOfTenOrMoreCategories) {
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    WorldOptions options;
    options.seed = seed;
    const World world = World::Generate(options);
    const auto n = world.objects().size();
    EXPECT_GE(n, 20u) << "seed " << seed;
    EXPECT_LE(n, 60u) << "seed " << seed;
    std::set<std::string> categories;
    for (const SimObject& o : world.objects()) categories.insert(o.category);
    EXPECT_GE(categories.size(), 10u) << "seed " << seed;
    EXPECT_EQ(world.rooms().size(), 4u);
    EXPECT_GE(world.passages().size(), 3u);  // every room joined
  }
}

TEST(World, IdsAreUniqueWithCategoriesAndStuffFirst) {
  const World world = World::Generate(WorldOptions{});
  EXPECT_EQ(world.CategoryOf(1), "floor");
  EXPECT_EQ(world.CategoryOf(2), "ceiling");
  std::set<int> ids;
  for (const auto& [id, category] : world.Categories()) {
    EXPECT_TRUE(ids.insert(id).second) << id;
    EXPECT_EQ(world.CategoryOf(id), category);
  }
  std::set<int> wall_ids;
  for (const World::Wall& w : world.walls()) {
    EXPECT_EQ(world.CategoryOf(w.instance_id), "wall");
    EXPECT_TRUE(w.a.x == w.b.x || w.a.y == w.b.y);  // axis aligned
    wall_ids.insert(w.instance_id);
  }
  EXPECT_GE(wall_ids.size(), 16u);  // four sides per room
  for (const SimObject& o : world.objects()) {
    EXPECT_FALSE(World::IsStuff(o.category));
    EXPECT_EQ(world.CategoryOf(o.instance_id), o.category);
    EXPECT_GT(*wall_ids.rbegin(), 0);
    EXPECT_GT(o.instance_id, *wall_ids.rbegin());
  }
  EXPECT_THROW(world.CategoryOf(100000), Error);
  EXPECT_THROW(world.CategoryOf(0), Error);
}

TEST(World, ObjectsDoNotOverlapAndStayInsideRooms) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    WorldOptions options;
    options.seed = seed;
    const World world = World::Generate(options);
    const auto& objects = world.objects();
    for (std::size_t i = 0; i < objects.size(); ++i) {
      EXPECT_GE(world.RoomOf(objects[i].center), 0);
      for (std::size_t j = i + 1; j < objects.size(); ++j) {
        const double gx = std::abs(objects[i].center.x - objects[j].center.x) -
                          objects[i].half_extent.x - objects[j].half_extent.x;
        const double gy = std::abs(objects[i].center.y - objects[j].center.y) -
                          objects[i].half_extent.y - objects[j].half_extent.y;
        EXPECT_TRUE(gx > 0 || gy > 0) << "seed " << seed << ": objects " << i << " and " << j;
      }
    }
  }
}

TEST(World, SomeObjectsRepeatTheSameLook) {
  int repeated = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    WorldOptions options;
    options.seed = seed;
    const World world = World::Generate(options);
    std::map<std::pair<std::string, int>, int> looks;
    for (const SimObject& o : world.objects()) {
      const World::Look& l = world.LookOf(o.instance_id);
      ++looks[{o.category, l.colour[0] * 65536 + l.colour[1] * 256 + l.colour[2]}];
    }
    for (const auto& [key, count] : looks) repeated += count > 1;
  }
  EXPECT_GT(repeated, 0);
}

TEST(World, WallsOfAHandBuiltLayoutFollowTheFreeSpace) {
  World::Layout layout;
  layout.rooms = {cv::Rect2d(0, 0, 4, 4), cv::Rect2d(4.2, 0, 4, 4)};
  layout.passages = {cv::Rect2d(4, 1.5, 0.2, 1)};  // a door through the 0.2 m wall
  const World world = World::FromLayout(layout);
  // 2 rooms x 4 sides, the shared sides split by the door, plus 2 jambs.
  EXPECT_EQ(world.walls().size(), 12u);
  EXPECT_TRUE(world.IsFree(4.1, 2.0, 0.2));   // in the door
  EXPECT_FALSE(world.IsFree(4.1, 0.5, 0.0));  // inside the wall
  EXPECT_FALSE(world.IsFree(4.1, 1.6, 0.2));  // too close to a jamb
  EXPECT_EQ(world.RoomOf({1, 1}), 0);
  EXPECT_EQ(world.RoomOf({5, 1}), 1);
  EXPECT_EQ(world.RoomOf({4.1, 2}), -1);
  EXPECT_THROW(World::FromLayout(World::Layout{}), Error);
}

TEST(World, OccupancyGridMatchesIsFree) {
  const World world = testing::OneRoom(0, 0, 4, 3, {testing::Box("crate", 2, 1.5, 0.3, 0.3, 0, 0.5)});
  const cv::Mat grid = world.Occupancy(0.2);
  const double cell = world.options().cell_size;
  const cv::Point2d o = world.Origin();
  ASSERT_EQ(grid.cols, static_cast<int>(std::ceil(world.Extent().width / cell)));
  int mismatches = 0;
  for (int r = 0; r < grid.rows; r += 3)
    for (int c = 0; c < grid.cols; c += 3)
      mismatches += (grid.at<std::uint8_t>(r, c) == 0) !=
                    world.IsFree(o.x + (c + 0.5) * cell, o.y + (r + 0.5) * cell, 0.2);
  EXPECT_EQ(mismatches, 0);
  // The crate's inflated footprint is blocked, the room's middle-left free.
  auto cell_of = [&](double x, double y) {
    return grid.at<std::uint8_t>(static_cast<int>((y - o.y) / cell), static_cast<int>((x - o.x) / cell));
  };
  EXPECT_EQ(cell_of(2.0, 1.5), 255);
  EXPECT_EQ(cell_of(2.45, 1.5), 255);
  EXPECT_EQ(cell_of(0.8, 1.5), 0);
}

}  // namespace
}  // namespace robohop::simulation
