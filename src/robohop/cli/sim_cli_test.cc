// `robohop sim`: a teach run's folder is what `robohop eval association`
// and `robohop map` read; the output folder is protected; the binary's
// JSON and exit codes.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robohop/cli/sim_commands.h"
#include "robohop/cli/cli_test_util.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/evaluation/association_eval.h"
#include "robohop/testing/testing.h"

namespace robohop::cli {
namespace {

SimTeachCommand SmallTeach(const std::string& output) {
  SimTeachCommand c;
  c.world.seed = 2;
  c.camera.width = 96;
  c.camera.height = 72;
  c.teach.waypoints = 2;
  c.teach.step_m = 0.5;
  c.output = output;
  c.progress = false;
  return c;
}

TEST(SimCli, TeachRunIsAnAssociationDataset) {
  robohop::testing::TempDir tmp;
  const std::string out = tmp.File("teach");
  const Json r = RunSimTeach(SmallTeach(out));
  const std::size_t images = r["images"].get<std::size_t>();
  ASSERT_GE(images, 5u);
  EXPECT_GE(r["categories"].get<std::size_t>(), 10u);
  const auto categories = ReadCategories(out + "/categories.json");
  EXPECT_EQ(categories.at(1), "floor");
  const cv::Mat mask = ReadInstanceMask(out + "/instances/00000.png");
  EXPECT_EQ(mask.size(), cv::Size(96, 72));
  AssociationEvalOptions options;
  const AssociationEvalResult eval = EvaluateAssociationDataset(out, options, {}, 1);
  EXPECT_EQ(eval.images, images);
  EXPECT_GT(eval.segments, 0u);
  ASSERT_FALSE(eval.descriptors.empty());
  // Consecutive teach images overlap, so most segments find their instance.
  EXPECT_GT(eval.descriptors[0].instance_accuracy, 0.5);
}

TEST(SimCli, RefusesANonEmptyFolderUnlessOverwrite) {
  robohop::testing::TempDir tmp;
  const std::string out = tmp.File("teach");
  std::filesystem::create_directories(out);
  std::ofstream(out + "/note.txt") << "keep";
  SimTeachCommand c = SmallTeach(out);
  try {
    RunSimTeach(c);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
  }
  c.overwrite = true;
  RunSimTeach(c);
  EXPECT_TRUE(std::filesystem::exists(out + "/note.txt"));  // only the run is replaced
  EXPECT_TRUE(std::filesystem::exists(out + "/poses.json"));
  c.world.rooms = 0;
  EXPECT_THROW(RunSimTeach(c), Error);
}

// Exit code and stdout of the binary (stderr dropped).
int RunBinary(const std::string& args, std::string* out) {
  const robohop::testing::TempDir tmp;
  const CliRun r = RunRobohop(args, tmp);
  *out = r.out;
  return r.code;
}

TEST(SimCli, TopDownJsonAndExitCodes) {
  robohop::testing::TempDir tmp;
  std::string out;
  ASSERT_EQ(RunBinary("sim topdown --seed 4 --teach --json -o " + tmp.File("top.png"), &out), 0);
  const Json r = Json::parse(out);
  EXPECT_EQ(r["seed"].get<int>(), 4);
  EXPECT_GT(r["width"].get<int>(), 100);
  EXPECT_TRUE(std::filesystem::exists(tmp.File("top.png")));
  std::string ignored;
  EXPECT_EQ(RunBinary("sim teach --rooms 99 -o " + tmp.File("x"), &ignored), 2);  // usage
  SimTopDownCommand bad;
  bad.output = tmp.File("no/such/dir/top.png");
  EXPECT_THROW(RunSimTopDown(bad), Error);  // exit code 1 in the binary
}

TEST(SimCli, RelightWritesOnePngPerImageAndNamesBadFlags) {
  robohop::testing::TempDir tmp;
  std::string out;
  ASSERT_EQ(RunBinary("sim topdown --seed 4 -o " + tmp.File("in/a.png"), &out), 1);  // no folder yet
  std::filesystem::create_directories(tmp.File("in"));
  ASSERT_EQ(RunBinary("sim topdown --seed 4 -o " + tmp.File("in/a.png"), &out), 0);
  ASSERT_EQ(RunBinary("sim relight " + tmp.File("in") + " -o " + tmp.File("out") +
                          " --exposure 0.2 --cast 1,0.9,0.6 --noise 3 --json",
                      &out),
            0);
  const Json r = Json::parse(out);
  EXPECT_EQ(r["images"].get<int>(), 1);
  EXPECT_EQ(r["change"]["gain_bgr"][2].get<double>(), 0.6);
  const cv::Mat in = ReadImage(tmp.File("in/a.png")), lit = ReadImage(tmp.File("out/a.png"));
  EXPECT_EQ(lit.size(), in.size());
  EXPECT_LT(cv::mean(lit)[0], cv::mean(in)[0]);
  // An existing output is kept unless --overwrite; bad values name the flag.
  EXPECT_EQ(RunBinary("sim relight " + tmp.File("in") + " -o " + tmp.File("out"), &out), 1);
  EXPECT_EQ(RunBinary("sim relight " + tmp.File("in") + " -o " + tmp.File("out") + " --overwrite", &out), 0);
  EXPECT_EQ(RunBinary("sim relight " + tmp.File("in") + " -o " + tmp.File("o2") + " --exposure 0", &out), 2);
  EXPECT_EQ(RunBinary("sim relight " + tmp.File("in") + " -o " + tmp.File("o2") + " --cast 1,2", &out), 2);
  EXPECT_FALSE(std::filesystem::exists(tmp.File("o2/a.png")));
}

}  // namespace
}  // namespace robohop::cli
