// The join of a sharded build equals the single run (issue 27).
#include "robohop/sessions/shards.h"

#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop::sessions {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> WriteDemo(const testing::TempDir& dir, int frames) {
  simulation::DemoSequenceOptions demo;
  demo.frames = frames;
  demo.width = 160;
  demo.height = 120;
  const auto images = simulation::RenderDemoSequence(demo);
  fs::create_directories(dir.path() / "images");
  std::vector<std::string> paths;
  for (std::size_t i = 0; i < images.size(); ++i) {
    paths.push_back((dir.path() / "images" / ("frame_" + std::to_string(100 + i) + ".png")).string());
    cv::imwrite(paths.back(), images[i]);
  }
  return paths;
}

// Builds the N shards in memory and joins them.
TopologicalMap JoinInMemory(const std::vector<std::string>& paths, const MapBuildOptions& options, std::uint32_t n,
                            ShardJoinReport* report = nullptr) {
  std::vector<TopologicalMap> shards;
  ShardCheck check;
  for (std::uint32_t k = 0; k < n; ++k) {
    shards.push_back(BuildShard(paths, options, {k, n}));
    check.Add(shards.back(), "shard " + std::to_string(k));
  }
  EXPECT_EQ(check.Order().size(), n);
  ShardJoiner joiner(check.Build(), check.Nodes());
  for (std::uint32_t k = 0; k < n; ++k) joiner.Add(std::move(shards[k]), "shard " + std::to_string(k));
  return joiner.Finish(report);
}

// Equal in everything but the session's id and created time (a single run
// draws the id at random and reads the clock; the join takes shard 0's).
void ExpectEqualsOneRun(const TopologicalMap& one_run, const TopologicalMap& joined) {
  ASSERT_EQ(one_run.sessions.size(), 1u);
  ASSERT_EQ(joined.sessions.size(), 1u);
  TopologicalMap expected = one_run;
  expected.sessions[0].id = joined.sessions[0].id;
  expected.sessions[0].created = joined.sessions[0].created;
  testing::ExpectMapsEqual(expected, joined);
}

// Inter edges whose frames are more than `gap` apart.
std::size_t InterEdgesSpanning(const TopologicalMap& map, std::uint32_t gap) {
  std::size_t n = 0;
  for (const Edge& e : map.edges) {
    if (e.type != EdgeType::kInter) continue;
    const std::uint32_t a = map.nodes[e.source.value].frame.value, b = map.nodes[e.target.value].frame.value;
    n += (a > b ? a - b : b - a) > gap ? 1 : 0;
  }
  return n;
}

class ShardJoin : public ::testing::Test {
 protected:
  void SetUp() override { paths_ = WriteDemo(dir_, 14); }
  testing::TempDir dir_;
  std::vector<std::string> paths_;
};

TEST_F(ShardJoin, EqualsOneRunForOneThreeAndSevenShards) {
  const MapBuildOptions options;
  const TopologicalMap one = BuildMap(paths_, options);
  for (const std::uint32_t n : {1u, 3u, 7u}) {
    SCOPED_TRACE(std::to_string(n) + " shards");
    ShardJoinReport report;
    const TopologicalMap joined = JoinInMemory(paths_, options, n, &report);
    ExpectEqualsOneRun(one, joined);
    EXPECT_EQ(report.shards, n);
    if (n > 1) EXPECT_GT(report.boundary_edges, 0u);  // the boundaries were computed, not carried
  }
}

TEST_F(ShardJoin, EqualsOneRunWithKeypointAssociation) {
  MapBuildOptions options;
  options.keypoints.method = keypoints::KeypointMethod::kSift;
  for (const Association a : {Association::kEither, Association::kBoth}) {
    SCOPED_TRACE(AssociationName(a));
    options.graph.association = a;
    const TopologicalMap one = BuildMap(paths_, options);
    ASSERT_EQ(one.keypoints.size(), one.NumFrames());
    ExpectEqualsOneRun(one, JoinInMemory(paths_, options, 3));
  }
}

// Shards of 2 frames and a window of 5: a shard's first frames reach back
// over two shards; with the loop closed, the last frames to the first; with a
// threshold nothing passes, every pair a fallback edge.
TEST_F(ShardJoin, EqualsOneRunWithAWindowWiderThanAShardAndTheLoopClosed) {
  MapBuildOptions options;
  options.graph.inter_window = 5;
  for (const bool close : {false, true}) {
    SCOPED_TRACE(close ? "close_loop" : "open");
    options.graph.close_loop = close;
    const TopologicalMap one = BuildMap(paths_, options);
    ShardJoinReport report;
    const TopologicalMap joined = JoinInMemory(paths_, options, 7, &report);
    ExpectEqualsOneRun(one, joined);
    EXPECT_GT(InterEdgesSpanning(joined, 3), 0u);  // edges over more than a shard's width
    if (close) EXPECT_GT(report.closing_edges, 0u);
  }
  options.graph.inter_threshold = 1.0f;  // no Eq. 1 edge: the fallback alone
  options.graph.close_loop = true;
  ExpectEqualsOneRun(BuildMap(paths_, options), JoinInMemory(paths_, options, 7));
}

// Through the files: shards written by BuildShardFile, joined from their
// folder, saved and loaded, equal the single run saved and loaded.
TEST_F(ShardJoin, ShardFilesJoinToTheOneRunMapFile) {
  MapBuildOptions options;
  options.keypoints.method = keypoints::KeypointMethod::kOrb;
  options.graph.association = Association::kEither;
  const std::string shard_dir = dir_.File("shards");
  for (const std::uint32_t k : {2u, 0u, 1u}) BuildShardFile(paths_, options, {k, 3}, shard_dir);
  ShardJoinReport report;
  std::vector<std::string> order;
  const TopologicalMap joined = JoinShardFiles({shard_dir}, &report, &order);
  ASSERT_EQ(order.size(), 3u);
  EXPECT_EQ(fs::path(order[1]).filename(), "shard-00001-of-00003.db");
  SaveNewMap(joined, dir_.File("joined.db"));
  SaveNewMap(BuildMap(paths_, options), dir_.File("one.db"));
  const TopologicalMap a = LoadMap(dir_.File("one.db")), b = LoadMap(dir_.File("joined.db"));
  ExpectEqualsOneRun(a, b);
  // Joining the same files again gives the same map, session id and time included.
  testing::ExpectMapsEqual(b, JoinShardFiles(order));
}

TEST_F(ShardJoin, MissingDuplicateAndForeignShardsAreRefusedNamingThem) {
  const MapBuildOptions options;
  const std::string dir = dir_.File("shards");
  for (const std::uint32_t k : {0u, 2u, 3u}) BuildShardFile(paths_, options, {k, 4}, dir);
  testing::ExpectErrorContaining([&] { JoinShardFiles({dir}); },
                                 {"1 of the 4 shards", "missing", "1 (shard-00001-of-00004.db)"});
  // The same shard twice (a copy under another name).
  fs::copy_file(fs::path(dir) / "shard-00002-of-00004.db", dir_.File("copy.db"));
  testing::ExpectErrorContaining([&] { JoinShardFiles({dir, dir_.File("copy.db")}); },
                                 {"shard 2/4 is given twice", "shard-00002-of-00004.db", "copy.db"});
  // Shard 1 of another build (another inter window).
  MapBuildOptions other = options;
  other.graph.inter_window = 2;
  const std::string other_dir = dir_.File("other");
  const ShardFileResult foreign = BuildShardFile(paths_, other, {1, 4}, other_dir);
  testing::ExpectErrorContaining([&] { JoinShardFiles({dir, foreign.path}); },
                                 {foreign.path, "another build", "graph.inter_window"});
  // A shard of another image list.
  const std::vector<std::string> fewer(paths_.begin(), paths_.end() - 1);
  const ShardFileResult listed = BuildShardFile(fewer, options, {1, 4}, dir_.File("fewer"));
  testing::ExpectErrorContaining([&] { JoinShardFiles({dir, listed.path}); },
                                 {listed.path, "another build", "images"});
  // A map that is no shard.
  SaveNewMap(BuildMap(paths_, options), dir_.File("plain.db"));
  testing::ExpectErrorContaining([&] { JoinShardFiles({dir, dir_.File("plain.db")}); },
                                 {"plain.db is not a shard file"});
  testing::ExpectErrorContaining([&] { JoinShardFiles({dir_.File("nothing")}); }, {"nothing", "no such file"});
  // In a folder whose names look complete (read once each, in name order),
  // a file that is not its name's shard, or of another build, is caught
  // and named as well.
  const fs::path named = dir_.path() / "named";
  fs::create_directories(named);
  for (const char* f : {"shard-00000-of-00004.db", "shard-00002-of-00004.db", "shard-00003-of-00004.db"})
    fs::copy_file(fs::path(dir) / f, named / f);
  fs::copy_file(fs::path(dir) / "shard-00002-of-00004.db", named / "shard-00001-of-00004.db");
  testing::ExpectErrorContaining([&] { JoinShardFiles({named.string()}); },
                                 {"shard 2/4 is given twice", "shard-00001-of-00004.db", "shard-00002-of-00004.db"});
  fs::remove(named / "shard-00001-of-00004.db");
  fs::copy_file(foreign.path, named / "shard-00001-of-00004.db");
  testing::ExpectErrorContaining([&] { JoinShardFiles({named.string()}); },
                                 {"shard-00001-of-00004.db is a shard of another build", "graph.inter_window"});
}

// Gardens Point day_left (issue 27's acceptance, on 40 of its frames here;
// bench/ and the closing note measure all 200).
TEST(ShardJoinGardensPoint, DayLeftInFourShardsEqualsOneRun) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const fs::path folder = fs::path(shared) / "data" / "gardens_point" / "day_left";
  if (!fs::is_directory(folder)) GTEST_SKIP() << folder << " is absent; skipping the Gardens Point join";
  std::vector<std::string> paths = ListImages({folder.string()});
  paths.resize(std::min<std::size_t>(paths.size(), 40));
  MapBuildOptions options;
  options.keypoints.method = keypoints::KeypointMethod::kSift;
  options.graph.association = Association::kEither;
  ExpectEqualsOneRun(BuildMap(paths, options), JoinInMemory(paths, options, 4));
}

}  // namespace
}  // namespace robohop::sessions
