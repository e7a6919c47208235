// Sharded navigation evaluation (issue 27): shards of a tiny grid, joined,
// give the whole run's result; the join refuses missing, doubled and
// foreign shards naming them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "robohop/core/error.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

namespace fs = std::filesystem;

// Two seeds x 2 episodes x (continuous, discrete) x easy, classical and the
// random walk: 12 episodes (small worlds, short teach runs, 160 x 120).
NavigationEvalOptions TinyGrid() {
  NavigationEvalOptions o;
  o.seeds = {3, 4};
  o.episodes = 2;
  o.world.rooms = 2;
  o.world.min_objects = 12;
  o.world.max_objects = 16;
  o.teach.waypoints = 2;  // a short teach run, small images: a cheap map per seed
  o.camera.width = 160;
  o.camera.height = 120;
  o.settings = {NavigationSetting::kClassical, NavigationSetting::kRandomWalk};
  o.modes = {navigation::ControllerMode::kContinuous, navigation::ControllerMode::kDiscrete};
  o.splits = {NavigationSplit::kEasy};
  o.max_steps = 25;
  o.threads = 2;
  o.trace = true;
  return o;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectSameEpisode(const NavigationEpisode& a, const NavigationEpisode& b, std::size_t i) {
  SCOPED_TRACE("episode " + std::to_string(i));
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.episode, b.episode);
  EXPECT_EQ(a.setting, b.setting);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.split, b.split);
  EXPECT_EQ(a.goal_instance, b.goal_instance);
  EXPECT_EQ(a.goal_node_ids, b.goal_node_ids);
  EXPECT_EQ(a.start_distance, b.start_distance);
  EXPECT_EQ(a.final_distance, b.final_distance);
  EXPECT_EQ(a.path_length, b.path_length);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.spl, b.spl);
  EXPECT_EQ(a.soft_spl, b.soft_spl);
  EXPECT_EQ(a.final_state, b.final_state);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_EQ(a.trajectory[k].x, b.trajectory[k].x);
    EXPECT_EQ(a.trajectory[k].yaw, b.trajectory[k].yaw);
  }
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t k = 0; k < a.trace.size(); ++k) {
    EXPECT_EQ(a.trace[k].state, b.trace[k].state);
    EXPECT_EQ(a.trace[k].v, b.trace[k].v);
    EXPECT_EQ(a.trace[k].best_similarity, b.trace[k].best_similarity);
    EXPECT_EQ(a.trace[k].localized_frame, b.trace[k].localized_frame);
  }
}

TEST(NavigationShards, GridOrderIsSeedFirstAndAPermutation) {
  const NavigationEvalOptions o = TinyGrid();
  const std::vector<std::size_t> order = NavigationGridOrder(o);
  // 2 settings: classical x 2 modes, random walk x 1 (no modes): 3 x 2 seeds x 2 episodes.
  ASSERT_EQ(order.size(), 12u);
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i);
  // The single run's order: setting, mode, split, seed, map, episode; so
  // seed 3's episodes are 0-1 (classical continuous), 4-5 (discrete), 8-9
  // (random walk), and they come first.
  EXPECT_EQ(std::vector<std::size_t>(order.begin(), order.begin() + 6),
            (std::vector<std::size_t>{0, 1, 4, 5, 8, 9}));
}

TEST(NavigationShards, ShardsCombinedEqualTheWholeRun) {
  const testing::TempDir dir;
  const NavigationEvalOptions whole_options = [&] {
    NavigationEvalOptions o = TinyGrid();
    o.output_dir = (fs::path(dir.path()) / "whole").string();
    return o;
  }();
  const NavigationEvalResult whole = EvaluateNavigation(whole_options);
  ASSERT_EQ(whole.episodes.size(), 12u);
  const std::string shards = (fs::path(dir.path()) / "shards").string();
  for (int k = 0; k < 3; ++k) {  // 3 shards of 4 episodes; shard 1 spans both seeds
    NavigationEvalOptions o = TinyGrid();
    o.threads = 1;  // not part of the run's identity
    o.shard = std::to_string(k) + "/3";
    o.output_dir = shards;
    const NavigationEvalResult r = EvaluateNavigation(o);
    EXPECT_EQ(r.shard, o.shard);
    EXPECT_EQ(r.grid_episodes, 12u);
    EXPECT_EQ(r.episodes.size(), 4u);
    EXPECT_TRUE(fs::exists(fs::path(shards) / NavigationShardFileName(o.shard)));
  }
  EXPECT_FALSE(fs::exists(fs::path(shards) / "episodes.csv")) << "a shard writes no episodes.csv";
  const NavigationCombined c = CombineNavigationShards({shards});
  EXPECT_EQ(c.files.size(), 3u);
  EXPECT_TRUE(c.options.shard.empty());
  EXPECT_EQ(c.options.seeds, whole_options.seeds);
  EXPECT_EQ(c.options.max_steps, whole_options.max_steps);
  EXPECT_EQ(c.options.world.rooms, whole_options.world.rooms);
  EXPECT_TRUE(c.options.trace);
  ASSERT_EQ(c.result.episodes.size(), whole.episodes.size());
  for (std::size_t i = 0; i < whole.episodes.size(); ++i) ExpectSameEpisode(c.result.episodes[i], whole.episodes[i], i);
  ASSERT_EQ(c.result.summaries.size(), whole.summaries.size());
  for (std::size_t i = 0; i < whole.summaries.size(); ++i) {
    EXPECT_EQ(c.result.summaries[i].setting, whole.summaries[i].setting);
    EXPECT_EQ(c.result.summaries[i].mode, whole.summaries[i].mode);
    EXPECT_EQ(c.result.summaries[i].episodes, whole.summaries[i].episodes);
    EXPECT_EQ(c.result.summaries[i].success_rate, whole.summaries[i].success_rate);
    EXPECT_EQ(c.result.summaries[i].spl, whole.summaries[i].spl);
    EXPECT_EQ(c.result.summaries[i].steps, whole.summaries[i].steps);
  }
  EXPECT_EQ(c.result.success_rate, whole.success_rate);
  EXPECT_EQ(c.result.soft_spl, whole.soft_spl);
  // The whole run's episodes.csv, from the joined result.
  const std::string joined = (fs::path(dir.path()) / "joined").string();
  WriteNavigationEpisodesCsv(c.result, joined);
  EXPECT_EQ(ReadText((fs::path(joined) / "episodes.csv").string()),
            ReadText((fs::path(whole_options.output_dir) / "episodes.csv").string()));

  // Refusals, naming the shard or file.
  const std::string two = (fs::path(shards) / NavigationShardFileName("2/3")).string();
  const std::string saved = ReadText(two);
  fs::remove(two);
  try {
    CombineNavigationShards({shards});
    ADD_FAILURE() << "a missing shard was not refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 3 shards missing: navigation-shard-00002-of-00003.json"),
              std::string::npos)
        << e.what();
  }
  { std::ofstream(two) << saved; }
  const std::string zero = (fs::path(shards) / NavigationShardFileName("0/3")).string();
  const std::string one = (fs::path(shards) / NavigationShardFileName("1/3")).string();
  try {
    CombineNavigationShards({shards, one});
    ADD_FAILURE() << "a doubled shard was not refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shard 1 of 3 given twice"), std::string::npos) << e.what();
  }
  // A shard of another run: shard 0's file with another max_steps.
  const std::string foreign = (fs::path(dir.path()) / NavigationShardFileName("0/3")).string();
  {
    std::string text = ReadText(zero);
    const std::string key = "\"max_steps\":25";
    ASSERT_NE(text.find(key), std::string::npos);
    text.replace(text.find(key), key.size(), "\"max_steps\":30");
    std::ofstream(foreign) << text;
  }
  try {
    CombineNavigationShards({one, two, foreign});
    ADD_FAILURE() << "a foreign shard was not refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(" is a shard of another run than "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_steps 25 vs 30"), std::string::npos) << e.what();
  }
  { std::ofstream(two) << "{\"format\": \"something else\"}"; }
  try {
    CombineNavigationShards({shards});
    ADD_FAILURE() << "a file of another format was not refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(two + ": not a navigation shard file"), std::string::npos) << e.what();
  }
}

TEST(NavigationShards, ShardOptionsAreChecked) {
  NavigationEvalOptions o = TinyGrid();
  std::string error;
  o.shard = "5/5";
  o.output_dir = "/tmp/x";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("5/5"), std::string::npos) << error;
  o.shard = "1/5";
  o.output_dir.clear();
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("needs output_dir"), std::string::npos) << error;
  o.output_dir = "/tmp/x";
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.change = 0.3;
  o.settings = {NavigationSetting::kClassical};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("change > 0"), std::string::npos) << error;
  EXPECT_THROW(CombineNavigationShards({"/nonexistent/navigation-shard-00000-of-00001.json"}), Error);
}

}  // namespace
}  // namespace robohop
