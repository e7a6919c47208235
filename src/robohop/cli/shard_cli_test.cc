// Sharded builds end to end (issue 27): `robohop map --shard K/N` and
// `robohop merge --shards`, their exit codes and messages, against a single
// `robohop map` run of the same images.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Neither variable `--shard auto/N` reads, whatever the test runs under.
const char* const kNoShardEnv = "-u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX";

class ShardCli : public ::testing::Test {
 protected:
  void SetUp() override {
    simulation::DemoSequenceOptions demo;
    demo.frames = 10;
    demo.width = 160;
    demo.height = 120;
    const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
    images_ = tmp_.File("images");
    fs::create_directories(images_);
    for (std::size_t i = 0; i < images.size(); ++i)
      cv::imwrite(images_ + "/f" + std::to_string(100 + i) + ".png", images[i]);
  }
  CliRun Run(const std::string& args) { return RunRobohopWithEnv(kNoShardEnv, args, tmp_); }
  // The edge list of a map (export --format edgelist), as bytes.
  std::string EdgeList(const std::string& map) {
    const std::string out = map + ".edges.txt";
    const CliRun r = Run("export " + map + " --format edgelist -o " + out);
    EXPECT_EQ(r.code, 0) << r.err;
    return testing::ReadFileBytes(out);
  }
  // Builds the N shards of `inputs` into `dir` (each must exit 0).
  void BuildShards(const std::string& inputs, int n, const std::string& dir, const std::string& flags = "") {
    for (int k = 0; k < n; ++k) {
      const CliRun r = Run("map " + inputs + " -o " + dir + " --shard " + std::to_string(k) + "/" +
                           std::to_string(n) + flags);
      ASSERT_EQ(r.code, 0) << r.err;
    }
  }
  testing::TempDir tmp_;
  std::string images_;
};

TEST_F(ShardCli, ShardsMergedEqualOneRunByteForByte) {
  const std::string one = tmp_.File("one.db");
  ASSERT_EQ(Run("map " + images_ + " -o " + one + " --window 4").code, 0);
  const std::string dir = tmp_.File("shards");
  BuildShards(images_, 3, dir, " --window 4");  // a window wider than a 3-frame shard
  const std::string joined = tmp_.File("joined.db");
  const CliRun r = Run("merge --shards " + dir + " -o " + joined + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_EQ(j["shard_count"], 3);
  EXPECT_EQ(j["frames"], 10);
  EXPECT_GT(j["boundary_edges"].get<int>(), 0);
  ASSERT_EQ(j["shards"].size(), 3u);
  EXPECT_EQ(fs::path(j["shards"][2].get<std::string>()).filename(), "shard-00002-of-00003.db");
  EXPECT_EQ(EdgeList(joined), EdgeList(one));
  // Descriptors bit for bit (and everything else but the session's id and time).
  TopologicalMap expected = LoadMap(one);
  const TopologicalMap actual = LoadMap(joined);
  expected.sessions[0].id = actual.sessions[0].id;
  expected.sessions[0].created = actual.sessions[0].created;
  testing::ExpectMapsEqual(expected, actual);
  // A finished shard is not redone.
  const CliRun again = Run("map " + images_ + " -o " + dir + " --shard 1/3 --window 4");
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("shard 1/3 already built"), std::string::npos) << again.out;
}

TEST_F(ShardCli, AnImageListMapsAsTheFolderDoesWithAndWithoutShards) {
  // Relative paths are relative to the list's folder: the list in tmp names
  // "images/f100.png", which is the path `map images` maps.
  std::ofstream list(tmp_.File("list.txt"));
  list << "# the demo frames\n\n";
  for (int i = 0; i < 10; ++i) list << "images/f" << 100 + i << ".png\n";
  list.close();
  const std::string by_folder = tmp_.File("folder.db"), by_list = tmp_.File("list.db");
  ASSERT_EQ(Run("map " + images_ + " -o " + by_folder + " --keypoints orb --association either").code, 0);
  const CliRun r = Run("map --image-list " + tmp_.File("list.txt") + " -o " + by_list +
                       " --keypoints orb --association either");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(EdgeList(by_list), EdgeList(by_folder));
  const std::string dir = tmp_.File("shards");
  BuildShards("--image-list " + tmp_.File("list.txt"), 4, dir, " --keypoints orb --association either");
  const std::string joined = tmp_.File("joined.db");
  ASSERT_EQ(Run("merge --shards " + dir + " -o " + joined).code, 0);
  EXPECT_EQ(EdgeList(joined), EdgeList(by_folder));
  EXPECT_EQ(LoadMap(joined).sessions[0].source, LoadMap(by_folder).sessions[0].source);
}

TEST_F(ShardCli, AShardKilledMidwayIsRedoneFromItsStart) {
  const std::string dir = tmp_.File("shards");
  BuildShards(images_, 3, dir);
  const std::string reference = tmp_.File("reference.db");
  ASSERT_EQ(Run("merge --shards " + dir + " -o " + reference).code, 0);
  // Shard 1 again, killed while it writes its file: a partial file is left.
  fs::remove(fs::path(dir) / "shard-00001-of-00003.db");
  const CliRun killed = RunRobohopWithEnv(std::string(kNoShardEnv) + " ROBOHOP_FAULT_KILL_AT=6",
                                          "map " + images_ + " -o " + dir + " --shard 1/3", tmp_);
  ASSERT_TRUE(killed.killed) << killed.code << " " << killed.err;
  EXPECT_FALSE(fs::exists(fs::path(dir) / "shard-00001-of-00003.db"));
  bool partial = false;
  for (const auto& e : fs::directory_iterator(dir))
    partial |= e.path().filename().string().find("shard-00001-of-00003.db.partial-") == 0;
  EXPECT_TRUE(partial);
  // Without shard 1 the merge is refused naming it, and writes nothing.
  const std::string joined = tmp_.File("joined.db");
  const CliRun refused = Run("merge --shards " + dir + " -o " + joined);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("missing: 1 (shard-00001-of-00003.db)"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(joined));
  // The rerun builds it (no "already built"), removes the partial file, and
  // the merge equals the one before.
  const CliRun rerun = Run("map " + images_ + " -o " + dir + " --shard 1/3");
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  EXPECT_EQ(rerun.out.find("already built"), std::string::npos) << rerun.out;
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  ASSERT_EQ(Run("merge --shards " + dir + " -o " + joined).code, 0);
  EXPECT_EQ(EdgeList(joined), EdgeList(reference));
  EXPECT_TRUE(LoadMap(joined).descriptors == LoadMap(reference).descriptors);
}

TEST_F(ShardCli, ForeignShardsAreRefusedNamingThem) {
  const std::string dir = tmp_.File("shards");
  BuildShards(images_, 2, dir);
  // Another build's shard 1 (another processing width) in the merge.
  const std::string other = tmp_.File("other");
  BuildShards(images_, 2, other, " --width 128");
  const std::string foreign = (fs::path(other) / "shard-00001-of-00002.db").string();
  const std::string joined = tmp_.File("joined.db");
  const CliRun r = Run("merge --shards " + dir + " " + foreign + " -o " + joined);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(foreign + " is a shard of another build"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("processing_width"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(joined));
  // A shard of another N in the folder: the build is refused, naming it.
  const CliRun n = Run("map " + images_ + " -o " + dir + " --shard 0/3");
  EXPECT_EQ(n.code, 1);
  EXPECT_NE(n.err.find("shard-00000-of-00002.db is a shard of another build"), std::string::npos) << n.err;
  // A map that is no shard.
  const std::string plain = tmp_.File("plain.db");
  ASSERT_EQ(Run("map " + images_ + " -o " + plain).code, 0);
  const CliRun p = Run("merge --shards " + plain + " -o " + joined);
  EXPECT_EQ(p.code, 1);
  EXPECT_NE(p.err.find(plain + " is not a shard file"), std::string::npos) << p.err;
}

TEST_F(ShardCli, ImageListErrorsNameTheFileAndLine) {
  const std::string list = tmp_.File("list.txt");
  std::ofstream(list) << "images/f100.png\n# comment\nimages/nope.png\n";
  const CliRun r = Run("map --image-list " + list + " -o " + tmp_.File("x.db"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(list + ":3: 'images/nope.png' does not exist"), std::string::npos) << r.err;
  const CliRun shard = Run("map --image-list " + list + " -o " + tmp_.File("s") + " --shard 0/1");
  EXPECT_EQ(shard.code, 1);
  EXPECT_NE(shard.err.find(list + ":3:"), std::string::npos) << shard.err;
  EXPECT_EQ(Run("map --image-list " + list + " " + images_ + " -o " + tmp_.File("x.db")).code, 2);
  EXPECT_FALSE(fs::exists(tmp_.File("x.db")));
}

TEST_F(ShardCli, ShardParseErrorsExit2NamingTheFlag) {
  for (const std::string& spec : {"3/3", "1/0", "auto/3", "x/3", "1", "-1/3", "20/11"}) {
    SCOPED_TRACE(spec);
    const CliRun r = Run("map " + images_ + " -o " + tmp_.File("s") + " --shard " + spec);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--shard " + spec), std::string::npos) << r.err;
  }
  EXPECT_NE(Run("map " + images_ + " -o " + tmp_.File("s") + " --shard auto/3").err.find("JOB_COMPLETION_INDEX"),
            std::string::npos);
  // More shards than images, --append, --bag.
  EXPECT_EQ(Run("map " + images_ + " -o " + tmp_.File("s") + " --shard 0/11").code, 2);
  EXPECT_EQ(Run("map " + images_ + " -o " + tmp_.File("s") + " --shard 0/2 --append").code, 2);
  EXPECT_FALSE(fs::exists(tmp_.File("s")));
  // auto/N reads K from Slurm's variable, else Kubernetes'.
  const CliRun k8s = RunRobohopWithEnv(std::string(kNoShardEnv) + " JOB_COMPLETION_INDEX=1",
                                       "map " + images_ + " -o " + tmp_.File("s") + " --shard auto/2", tmp_);
  EXPECT_EQ(k8s.code, 0) << k8s.err;
  EXPECT_TRUE(fs::exists(tmp_.File("s/shard-00001-of-00002.db")));
  const CliRun slurm = RunRobohopWithEnv(std::string(kNoShardEnv) + " SLURM_ARRAY_TASK_ID=0 JOB_COMPLETION_INDEX=1",
                                         "map " + images_ + " -o " + tmp_.File("s") + " --shard auto/2 --json", tmp_);
  EXPECT_EQ(slurm.code, 0) << slurm.err;
  EXPECT_EQ(slurm.Json()["shard"]["index"], 0);
  EXPECT_EQ(slurm.Json()["shard"]["already_built"], false);
}

TEST_F(ShardCli, MergeShardsUsageErrorsExit2) {
  const std::string dir = tmp_.File("shards");
  BuildShards(images_, 2, dir);
  const std::string a = tmp_.File("a.db");
  ASSERT_EQ(Run("map " + images_ + " -o " + a).code, 0);
  for (const std::string& args : {"merge --shards " + dir, "merge --shards " + dir + " --into " + a,
                                  "merge " + a + " --shards " + dir + " -o " + tmp_.File("x.db")}) {
    SCOPED_TRACE(args);
    EXPECT_EQ(Run(args).code, 2);
  }
  EXPECT_FALSE(fs::exists(tmp_.File("x.db")));
}

}  // namespace
}  // namespace robohop
