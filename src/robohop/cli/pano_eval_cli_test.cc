// The robohop binary's pano, draw plan --pano, eval association and
// eval localization --inter-thresholds subcommands.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

namespace fs = std::filesystem;


TEST(PanoCli, WritesNumberedFramesAndJson) {
  testing::TempDir tmp;
  cv::Mat pano(128, 256, CV_8UC3);
  cv::randu(pano, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::imwrite(tmp.File("p.png"), pano);
  const CliRun r = RunRobohop("pano " + tmp.File("p.png") + " --frames 5 --fov 80 --width 64 --height 48 -o " +
                            tmp.File("out") + " --json",
                        tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  ASSERT_EQ(j["frames"].size(), 5u);
  EXPECT_DOUBLE_EQ(j["frames"][1]["yaw_deg"].get<double>(), 72.0);
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "out/frame_%03d.png", i);
    EXPECT_EQ(ReadImage(tmp.File(name)).size(), cv::Size(64, 48)) << name;
  }
  EXPECT_FALSE(fs::exists(tmp.File("out/frame_005.png")));
  EXPECT_EQ(ReadPanoSplit(tmp.File("out/pano.json")).views.size(), 5u);
  // Usage errors exit 2, bad input 1 with the file named.
  EXPECT_EQ(RunRobohop("pano " + tmp.File("p.png") + " --frames 0 -o " + tmp.File("o2"), tmp).code, 2);
  const CliRun missing = RunRobohop("pano " + tmp.File("nope.png") + " -o " + tmp.File("o3"), tmp);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nope.png"), std::string::npos) << missing.err;
}

// RunPano's typed report: the split as written, which the JSON and the text
// are written from.
TEST(PanoCli, TypedReportOfTheSplit) {
  testing::TempDir tmp;
  cv::Mat pano(128, 256, CV_8UC3);
  cv::randu(pano, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::imwrite(tmp.File("p.png"), pano);
  cli::PanoCommand c;
  c.panorama = tmp.File("p.png");
  c.output_dir = tmp.File("out");
  c.split.frames = 4;
  c.split.width = 32;
  c.split.height = 24;
  c.split.first_yaw_deg = 10;
  const cli::PanoReport r = cli::RunPano(c);
  EXPECT_EQ(r.panorama, c.panorama);
  EXPECT_EQ(r.json, (fs::path(c.output_dir) / "pano.json").string());
  EXPECT_EQ(r.options.width, 32);
  EXPECT_EQ(r.split.pano_size, cv::Size(256, 128));
  ASSERT_EQ(r.split.views.size(), 4u);
  EXPECT_DOUBLE_EQ(r.split.views[1].yaw_deg, 100.0);
  ASSERT_EQ(r.split.files.size(), 4u);
  EXPECT_EQ(r.split.files[3], "frame_003.png");
  const cli::Json j = cli::ResultJson(r);
  EXPECT_EQ(j["frames"][3]["path"], (fs::path(c.output_dir) / "frame_003.png").string());
  EXPECT_DOUBLE_EQ(j["frames"][1]["yaw_deg"].get<double>(), 100.0);
  EXPECT_EQ(j["pano_width"], 256);
  EXPECT_EQ(j["width"], 32);
  EXPECT_NE(cli::FormatPano(r).find("4 frames of 32x24 px"), std::string::npos) << cli::FormatPano(r);
}

// The paper's PanoContext setting on the real panorama: frames, a map that
// closes the loop, and plans drawn around the panorama.
TEST(PanoCli, RealPanoramaMapClosesTheLoopAndPlansDraw) {
  ROBOHOP_REQUIRE_SHARED(shared);
  testing::TempDir tmp;
  const std::string pano = shared + "/data/panorama/panocontext_bedroom.png";
  const std::string dir = tmp.File("frames");
  ASSERT_EQ(RunRobohop("pano " + pano + " --frames 12 --fov 90 --height 320 -o " + dir, tmp).code, 0);
  EXPECT_EQ(ListImages({dir}).size(), 12u);
  CliRun r = RunRobohop("map " + dir + " -o " + tmp.File("pano.db") + " --close-loop", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const TopologicalMap map = LoadMap(tmp.File("pano.db"));
  ASSERT_EQ(map.NumFrames(), 12u);
  std::size_t closing = 0;  // inter edges between frame 11 and frame 0
  for (const Edge& e : map.edges) {
    if (e.type != EdgeType::kInter) continue;
    const auto a = map.nodes[e.source.value].frame.value, b = map.nodes[e.target.value].frame.value;
    if ((a == 0 && b == 11) || (a == 11 && b == 0)) ++closing;
  }
  EXPECT_GT(closing, 0u);
  for (const char* mode : {"intra-dt", "intra-all"}) {
    const std::string out = tmp.File(std::string("plan_") + mode + ".png");
    r = RunRobohop("draw plan " + tmp.File("pano.db") + " --from-frame 2 --to-frame 10 --mode " + mode +
                    " --pano " + dir + "/pano.json -o " + out + " --json",
                tmp);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.Json()["figure"], "pano plan");
    // The panorama's 1024 x 512 scaled up to the minimum figure width.
    EXPECT_EQ(ReadImage(out).size(), cv::Size(1600, 800));
  }
  // The folder and the panorama image itself work too (the latter with the
  // map's frame size and the given field of view).
  EXPECT_EQ(RunRobohop("draw plan " + tmp.File("pano.db") + " --from-frame 0 --to-frame 6 --pano " + dir + " -o " +
                        tmp.File("a.png"),
                    tmp).code,
            0);
  EXPECT_EQ(RunRobohop("draw plan " + tmp.File("pano.db") + " --from-frame 0 --to-frame 6 --pano " + pano +
                        " --pano-fov 90 -o " + tmp.File("b.png"),
                    tmp).code,
            0);
  // A split that does not match the map is refused, naming the json.
  ASSERT_EQ(RunRobohop("pano " + pano + " --frames 6 -o " + tmp.File("six"), tmp).code, 0);
  r = RunRobohop("draw plan " + tmp.File("pano.db") + " --from-frame 0 --to-frame 6 --pano " + tmp.File("six") +
                  " -o " + tmp.File("c.png"),
              tmp);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("pano.json"), std::string::npos) << r.err;
}

// tmp/set: two views of a red box (instance 1) and a blue disc (2).
void WriteBoxAndDiscSet(const testing::TempDir& tmp) {
  fs::create_directories(tmp.path() / "set" / "images");
  fs::create_directories(tmp.path() / "set" / "instances");
  // Two views of a red box (1) and a blue disc (2), at other places.
  for (int v = 0; v < 2; ++v) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar::all(128)), ids = cv::Mat::zeros(240, 320, CV_16U);
    const cv::Rect box = v == 0 ? cv::Rect(40, 40, 60, 60) : cv::Rect(200, 120, 56, 56);
    const cv::Point disc = v == 0 ? cv::Point(220, 160) : cv::Point(80, 70);
    img(box).setTo(cv::Scalar(40, 40, 220));
    ids(box).setTo(1);
    cv::circle(img, disc, 32, cv::Scalar(220, 90, 30), cv::FILLED);
    cv::circle(ids, disc, 32, cv::Scalar(2), cv::FILLED);
    cv::imwrite(tmp.File("set/images/v" + std::to_string(v) + ".png"), img);
    cv::imwrite(tmp.File("set/instances/v" + std::to_string(v) + ".png"), ids);
  }
  std::ofstream(tmp.File("set/categories.json")) << R"({"1": "box", "2": "ball"})";
}

TEST(EvalAssociationCli, JsonContractOnAKnownAnswer) {
  testing::TempDir tmp;
  WriteBoxAndDiscSet(tmp);
  CliRun r = RunRobohop("eval association " + tmp.File("set") + " --json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  EXPECT_DOUBLE_EQ(j["instance_accuracy"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["category_accuracy"].get<double>(), 1.0);
  EXPECT_EQ(j["segments"].get<int>(), 4);
  EXPECT_EQ(j["results"].size(), 1u);
  r = RunRobohop("eval association " + tmp.File("set"), tmp);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("100.00%"), std::string::npos) << r.out;
  fs::remove(tmp.path() / "set" / "categories.json");
  r = RunRobohop("eval association " + tmp.File("set"), tmp);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("categories.json"), std::string::npos) << r.err;
}

// RunEvalAssociation's typed report: the evaluation's counts and rows,
// which the JSON and the text are written from.
TEST(EvalAssociationCli, TypedReportOnAKnownAnswer) {
  testing::TempDir tmp;
  WriteBoxAndDiscSet(tmp);
  cli::EvalAssociationCommand c;
  c.dataset = tmp.File("set");
  c.matches = true;
  c.threads = 1;
  c.progress = false;
  cli::EvalAssociationReport r = cli::RunEvalAssociation(c);
  EXPECT_EQ(r.dataset, c.dataset);
  EXPECT_TRUE(r.matches);
  EXPECT_EQ(r.options.min_iou, c.eval.min_iou);
  EXPECT_EQ(r.result.images, 2u);
  EXPECT_EQ(r.result.segments, 4u);
  EXPECT_EQ(r.result.instances, 2u);
  EXPECT_EQ(r.result.categories, 2u);
  ASSERT_EQ(r.result.descriptors.size(), 1u);
  EXPECT_DOUBLE_EQ(r.result.descriptors[0].instance_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.result.descriptors[0].category_accuracy, 1.0);
  EXPECT_EQ(r.result.descriptors[0].matches.size(), 4u);
  const cli::Json j = cli::ResultJson(r);
  EXPECT_EQ(j["dataset"], c.dataset);
  EXPECT_EQ(j["segments"], 4);
  EXPECT_EQ(j["descriptor"], r.result.descriptors[0].descriptor);
  EXPECT_EQ(j["results"][0]["matches"].size(), 4u);
  EXPECT_EQ(j["inter_edges"]["total"], r.result.edges.total);
  EXPECT_NE(cli::FormatEvalAssociation(r).find("100.00%"), std::string::npos);
  r.matches = false;  // the per-segment matches only when asked for
  EXPECT_FALSE(cli::ResultJson(r)["results"][0].contains("matches"));
}

TEST(EvalLocalizationCli, ThresholdSweepTableJsonAndHeatmap) {
  testing::TempDir tmp;
  simulation::DemoSequenceOptions demo;
  demo.frames = 12;
  const auto images = simulation::RenderDemoSequence(demo);
  fs::create_directories(tmp.path() / "map");
  fs::create_directories(tmp.path() / "query");
  for (std::size_t i = 0; i < images.size(); ++i)
    cv::imwrite(tmp.File((i % 2 ? "query/q" : "map/m") + std::to_string(10 + i) + ".png"), images[i]);
  const std::string base = "eval localization --map-images " + tmp.File("map") + " --query-images " +
                           tmp.File("query") + " --layers 0,1,2 --radius 1";
  CliRun r = RunRobohop(base + " --inter-thresholds none,0.95,0.8 --plot " + tmp.File("heat.png") + " --json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  ASSERT_EQ(j["results"].size(), 9u);
  EXPECT_TRUE(j["results"][0]["inter_threshold"].is_null());
  EXPECT_FALSE(j["results"][0]["inter"].get<bool>());
  EXPECT_DOUBLE_EQ(j["results"][3]["inter_threshold"].get<double>(), 0.95);
  EXPECT_TRUE(j["results"][3]["inter"].get<bool>());
  EXPECT_EQ(j["results"][8]["layers"].get<int>(), 2);
  EXPECT_EQ(j["grid"]["segment_recall_at_1"].size(), 3u);     // layers
  EXPECT_EQ(j["grid"]["segment_recall_at_1"][0].size(), 3u);  // thresholds
  EXPECT_DOUBLE_EQ(j["grid"]["segment_recall_at_1"][2][1].get<double>(),
                   j["results"][5]["segment_recall_at_1"].get<double>());
  EXPECT_FALSE(ReadImage(tmp.File("heat.png")).empty());
  // The text table has a column per threshold.
  r = RunRobohop(base + " --inter-thresholds none,0.9", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("none    0.90"), std::string::npos) << r.out;
  // --inter keeps working, and its rows say their threshold.
  r = RunRobohop(base + " --inter on --json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.Json()["results"][0]["inter"].get<bool>());
  EXPECT_FALSE(r.Json()["results"][0]["inter_threshold"].is_null());
  // A bad threshold is a usage error naming it.
  r = RunRobohop(base + " --inter-thresholds none,1.5", tmp);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("1.5"), std::string::npos) << r.err;
}

// RunEvalLocalization's typed report: the rows of the sweep, which the
// JSON's results and grid and the text table are written from.
TEST(EvalLocalizationCli, TypedReportOfASweep) {
  testing::TempDir tmp;
  simulation::DemoSequenceOptions demo;
  demo.frames = 8;
  const auto images = simulation::RenderDemoSequence(demo);
  fs::create_directories(tmp.path() / "map");
  fs::create_directories(tmp.path() / "query");
  for (std::size_t i = 0; i < images.size(); ++i)
    cv::imwrite(tmp.File((i % 2 ? "query/q" : "map/m") + std::to_string(10 + i) + ".png"), images[i]);
  cli::EvalLocalizationCommand c;
  c.map_images = {tmp.File("map")};
  c.query_images = {tmp.File("query")};
  c.eval.radius = 1;
  c.eval.layers = {0, 2};
  c.eval.inter_thresholds = {std::nullopt, 0.9f};
  c.plot = tmp.File("heat.png");
  c.threads = 1;
  c.progress = false;
  const cli::EvalLocalizationReport r = cli::RunEvalLocalization(c);
  EXPECT_EQ(r.map_images, 4u);
  EXPECT_EQ(r.query_images, 4u);
  EXPECT_EQ(r.options.layers, c.eval.layers);
  EXPECT_EQ(r.plot, c.plot);
  ASSERT_EQ(r.rows.size(), 4u);  // settings x layers
  EXPECT_EQ(r.rows[1].layers, 2);
  EXPECT_FALSE(r.rows[1].inter_threshold);
  EXPECT_TRUE(r.rows[2].inter);
  ASSERT_TRUE(r.rows[2].inter_threshold);
  EXPECT_FLOAT_EQ(*r.rows[2].inter_threshold, 0.9f);
  for (const LocalizationEvalRow& row : r.rows) {
    EXPECT_EQ(row.query_images, 4u);
    EXPECT_GE(row.segment_recall_at_1, 0.0);
    EXPECT_LE(row.segment_recall_at_1, 1.0);
  }
  const cli::Json j = cli::ResultJson(r);
  EXPECT_EQ(j["results"].size(), 4u);
  EXPECT_EQ(j["grid"]["segment_recall_at_1"][1][0].get<double>(), r.rows[1].segment_recall_at_1);
  EXPECT_EQ(j["grid"]["image_recall_at_1"][0][1].get<double>(), r.rows[2].image_recall_at_1);
  EXPECT_DOUBLE_EQ(j["inter_thresholds"][1].get<double>(), 0.9);
  EXPECT_EQ(j["plot"], c.plot);
  EXPECT_NE(cli::FormatEvalLocalization(r).find("none    0.90"), std::string::npos) << cli::FormatEvalLocalization(r);
}

TEST(PanoCli, HelpOnTheNewSubcommands) {
  testing::TempDir tmp;
  for (const char* sub : {"pano", "eval association", "eval localization", "draw plan"}) {
    const CliRun r = RunRobohop(std::string(sub) + " --help", tmp);
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
  EXPECT_NE(RunRobohop("eval localization --help", tmp).out.find("--inter-thresholds"), std::string::npos);
  EXPECT_NE(RunRobohop("draw plan --help", tmp).out.find("--pano"), std::string::npos);
}

TEST(ParseInterThresholds, NoneAndValues) {
  const auto t = cli::ParseInterThresholds({"none", "0.9", "off", "-0.5"});
  ASSERT_EQ(t.size(), 4u);
  EXPECT_FALSE(t[0].has_value());
  EXPECT_FLOAT_EQ(*t[1], 0.9f);
  EXPECT_FALSE(t[2].has_value());
  EXPECT_FLOAT_EQ(*t[3], -0.5f);
  EXPECT_THROW(cli::ParseInterThresholds({"0.9x"}), Error);
  EXPECT_THROW(cli::ParseInterThresholds({"2"}), Error);
}

}  // namespace
}  // namespace robohop
