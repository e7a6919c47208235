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
  const SimTeachReport r = RunSimTeach(SmallTeach(out));
  const std::size_t images = r.run.poses.size();
  ASSERT_GE(images, 5u);
  EXPECT_GE(r.categories, 10u);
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

// The typed reports of sim teach, topdown and relight, which their JSON and
// text are written from.
TEST(SimCli, TypedReports) {
  robohop::testing::TempDir tmp;
  SimTeachCommand teach = SmallTeach(tmp.File("teach"));
  teach.world.change = 0.3;
  const SimTeachReport t = RunSimTeach(teach);
  EXPECT_EQ(t.output, teach.output);
  EXPECT_EQ(t.world.seed, 2u);
  EXPECT_EQ(t.camera.width, 96);
  ASSERT_GE(t.run.poses.size(), 5u);
  EXPECT_EQ(t.run.path_m.size(), t.run.poses.size());
  EXPECT_GT(t.objects, t.categories);
  EXPECT_FALSE(t.changes.empty());  // a changed world lists its changes
  const Json tj = ResultJson(t);
  EXPECT_EQ(tj["images"], t.run.poses.size());
  EXPECT_EQ(tj["path_m"].get<double>(), t.run.path_m.back());
  EXPECT_EQ(tj["waypoints"], t.run.waypoints.size());
  EXPECT_EQ(tj["changes"].size(), t.changes.size());
  EXPECT_NE(FormatSimTeach(t).find("objects changed"), std::string::npos) << FormatSimTeach(t);

  SimTopDownCommand top;
  top.world.seed = 4;
  top.output = tmp.File("top.png");
  const SimTopDownReport d = RunSimTopDown(top);
  EXPECT_EQ(d.seed, 4u);
  EXPECT_EQ(d.size, ReadImage(top.output).size());
  EXPECT_EQ(ResultJson(d)["width"], d.size.width);
  EXPECT_GT(d.objects, 0u);

  SimRelightCommand relight;
  relight.inputs = {top.output};
  relight.output = tmp.File("relit");
  relight.change.exposure = 0.5;
  relight.progress = false;
  const SimRelightReport l = RunSimRelight(relight);
  ASSERT_EQ(l.written.size(), 1u);
  EXPECT_EQ(l.inputs, relight.inputs);
  EXPECT_EQ(l.written[0], tmp.File("relit/top.png"));
  EXPECT_EQ(l.change.exposure, 0.5);
  EXPECT_EQ(ResultJson(l)["images"], 1);
  EXPECT_EQ(ResultJson(l)["change"]["exposure"], 0.5);
  EXPECT_EQ(FormatSimRelight(l), "1 images relit into " + relight.output + "\n");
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
