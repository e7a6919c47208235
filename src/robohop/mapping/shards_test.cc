// Sharded builds (issue 27): the shard spec, file names and frame ranges,
// image lists, and the shard file's idempotent, atomic build.
#include "robohop/mapping/shards.h"

#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
namespace fs = std::filesystem;

ShardSpec Parse(const std::string& text, const std::map<std::string, std::string>& env = {}) {
  return ParseShardSpec(text, "--shard", [&](const char* name) -> const char* {
    const auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  });
}

TEST(ShardSpec, ParsesKOfNAndAutoFromSlurmThenKubernetes) {
  EXPECT_EQ(Parse("0/1"), (ShardSpec{0, 1}));
  EXPECT_EQ(Parse("6/7"), (ShardSpec{6, 7}));
  EXPECT_EQ(Parse("auto/4", {{"SLURM_ARRAY_TASK_ID", "3"}, {"JOB_COMPLETION_INDEX", "1"}}), (ShardSpec{3, 4}));
  EXPECT_EQ(Parse("auto/4", {{"JOB_COMPLETION_INDEX", "1"}}), (ShardSpec{1, 4}));
  EXPECT_EQ(ShardText({2, 5}), "2/5");
}

TEST(ShardSpec, RefusesNamingTheFlagAndTheRule) {
  testing::ExpectErrorContaining([] { Parse("4/4"); }, {"--shard 4/4", "K must be in [0, 4)"});
  testing::ExpectErrorContaining([] { Parse("0/0"); }, {"--shard 0/0", "N must be in [1, 99999]"});
  testing::ExpectErrorContaining([] { Parse("3"); }, {"--shard 3", "expected K/N"});
  testing::ExpectErrorContaining([] { Parse("-1/4"); }, {"--shard -1/4", "not a shard index"});
  testing::ExpectErrorContaining([] { Parse("1/4/2"); }, {"expected K/N"});
  testing::ExpectErrorContaining([] { Parse("1/x"); }, {"N 'x'"});
  testing::ExpectErrorContaining([] { Parse("auto/4"); },
                                 {"--shard auto/4", "SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX", "is set"});
  testing::ExpectErrorContaining([] { Parse("auto/4", {{"SLURM_ARRAY_TASK_ID", "4"}}); },
                                 {"SLURM_ARRAY_TASK_ID=4", "[0, 4)"});
  testing::ExpectErrorContaining([] { Parse("auto/4", {{"JOB_COMPLETION_INDEX", "x"}}); },
                                 {"JOB_COMPLETION_INDEX=x"});
}

TEST(ShardSpec, FileNamesAndFrameRanges) {
  EXPECT_EQ(ShardFileName({3, 7}), "shard-00003-of-00007.db");
  EXPECT_EQ(ParseShardFileName("shard-00003-of-00007.db"), (ShardSpec{3, 7}));
  for (const char* other : {"shard-00003-of-00007.db.lock", "shard-00007-of-00007.db", "shard-0003-of-00007.db",
                            "shard-00003-of-00007.db.partial-12-0", "x.db"})
    EXPECT_FALSE(ParseShardFileName(other).has_value()) << other;
  // The ranges partition the frames, in order, as evenly as floor division.
  for (const std::size_t frames : {7u, 14u, 200u})
    for (const std::uint32_t n : {1u, 3u, 7u}) {
      std::size_t next = 0;
      for (std::uint32_t k = 0; k < n; ++k) {
        const FrameRange r = ShardFrames(frames, {k, n});
        EXPECT_EQ(r.first, next);
        EXPECT_GE(r.size(), frames / n);
        EXPECT_LE(r.size(), frames / n + 1);
        next = r.end;
      }
      EXPECT_EQ(next, frames);
    }
}

class ImageList : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.path() / "lists" / "img");
    for (const char* name : {"a.png", "b.png"}) std::ofstream(dir_.path() / "lists" / "img" / name) << "x";
  }
  std::string Write(const std::string& text) {
    const std::string path = dir_.File("lists/day.txt");
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  testing::TempDir dir_;
};

TEST_F(ImageList, SkipsBlankAndCommentLinesAndResolvesRelativePathsAgainstTheListsFolder) {
  const std::string absolute = (dir_.path() / "lists" / "img" / "b.png").string();
  const std::string list = Write("# day run\n\nimg/a.png\r\n   \n  # indented comment\n " + absolute + " \n");
  const std::vector<std::string> paths = ReadImageList(list);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0], (fs::path(list).parent_path() / "img/a.png").string());
  EXPECT_EQ(paths[1], absolute);
}

TEST_F(ImageList, ErrorsNameTheFileAndLine) {
  const std::string list = Write("img/a.png\n# fine\nimg/missing.png\n");
  testing::ExpectErrorContaining([&] { ReadImageList(list); }, {list + ":3:", "'img/missing.png' does not exist",
                                                                "relative to the list's folder"});
  Write("img/a.png\nimg\n");
  testing::ExpectErrorContaining([&] { ReadImageList(list); }, {list + ":2:", "'img' is not a regular file"});
  std::string nul = "img/a.png\nimg/b";
  nul += '\0';
  Write(nul + ".png\n");
  testing::ExpectErrorContaining([&] { ReadImageList(list); }, {list + ":2:", "NUL byte"});
  Write("# nothing\n\n");
  testing::ExpectErrorContaining([&] { ReadImageList(list); }, {list, "no image paths"});
  testing::ExpectErrorContaining([&] { ReadImageList(dir_.File("none.txt")); }, {"none.txt", "no such file"});
  testing::ExpectErrorContaining([&] { ReadImageList(dir_.File("lists")); }, {"lists", "not a regular file"});
}

class ShardFile : public ::testing::Test {
 protected:
  void SetUp() override {
    simulation::DemoSequenceOptions demo;
    demo.frames = 8;
    demo.width = 160;
    demo.height = 120;
    const auto images = simulation::RenderDemoSequence(demo);
    fs::create_directories(dir_.path() / "images");
    for (std::size_t i = 0; i < images.size(); ++i) {
      paths_.push_back((dir_.path() / "images" / ("f" + std::to_string(100 + i) + ".png")).string());
      cv::imwrite(paths_.back(), images[i]);
    }
  }
  testing::TempDir dir_;
  std::vector<std::string> paths_;
  MapBuildOptions options_;
};

TEST_F(ShardFile, RecordsItsBuildAndTheWholeListsSession) {
  const TopologicalMap shard = BuildShard(paths_, options_, {1, 3});
  const std::optional<ShardRecord> r = ShardRecordOf(shard, "shard");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->spec, (ShardSpec{1, 3}));
  EXPECT_EQ(r->images, 8u);
  EXPECT_EQ(r->first_frame, 2u);  // frames [2, 5)
  EXPECT_EQ(r->frames, 3u);
  EXPECT_EQ(r->options_json, options_.ToJson());
  EXPECT_EQ(r->image_list_checksum, ImageListChecksum(paths_));
  EXPECT_EQ(shard.frames[0].source_path, paths_[2]);
  // The build options read back as the build's (the record is one more key).
  EXPECT_EQ(BuildOptionsOf(shard).ToJson(), options_.ToJson());
  // The session of the single run: the list's folder as source and name.
  ASSERT_EQ(shard.sessions.size(), 1u);
  EXPECT_EQ(shard.sessions[0].name, "images");
  EXPECT_EQ(shard.sessions[0].source, (dir_.path() / "images").string());
  EXPECT_FALSE(ShardRecordOf(BuildMap(paths_, options_), "plain").has_value());
  testing::ExpectErrorContaining([&] { BuildShard({paths_[0], paths_[1]}, options_, {0, 3}); },
                                 {"shard 0/3", "3 shards need at least 3 images", "has 2"});
}

TEST_F(ShardFile, AFinishedShardIsNotRedoneAndAnotherBuildIsRefused) {
  const std::string dir = dir_.File("out/shards");  // created with its parent
  const ShardFileResult first = BuildShardFile(paths_, options_, {0, 2}, dir);
  EXPECT_FALSE(first.already_built);
  EXPECT_EQ(first.path, (fs::path(dir) / "shard-00000-of-00002.db").string());
  const std::string bytes = testing::ReadFileBytes(first.path);
  const ShardFileResult again = BuildShardFile(paths_, options_, {0, 2}, dir);
  EXPECT_TRUE(again.already_built);
  EXPECT_EQ(again.map.NumFrames(), 4u);
  EXPECT_EQ(testing::ReadFileBytes(first.path), bytes);  // untouched
  // Only shard files of this build beside it: a rerun with other options...
  MapBuildOptions other = options_;
  other.processing_width = 128;
  testing::ExpectErrorContaining([&] { BuildShardFile(paths_, other, {1, 2}, dir); },
                                 {"shard-00000-of-00002.db", "another build", "processing_width"});
  testing::ExpectErrorContaining([&] { BuildShardFile(paths_, other, {0, 2}, dir); },
                                 {"shard-00000-of-00002.db", "another build", "--overwrite"});
  // ... or another N is refused, naming the file.
  testing::ExpectErrorContaining([&] { BuildShardFile(paths_, options_, {0, 3}, dir); },
                                 {"shard-00000-of-00002.db", "another build", "2 shards"});
  // --overwrite rebuilds this one.
  const ShardFileResult rebuilt = BuildShardFile(paths_, options_, {0, 2}, dir, /*overwrite=*/true);
  EXPECT_FALSE(rebuilt.already_built);
  const TopologicalMap loaded = LoadMap(rebuilt.path);
  EXPECT_EQ(loaded.edges.size(), first.map.edges.size());
  EXPECT_TRUE(loaded.descriptors == first.map.descriptors);
}

}  // namespace
}  // namespace robohop
