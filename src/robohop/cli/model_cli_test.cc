// The model commands end to end through the robohop binary: map with tiny
// CLIP/DINOv2 models (tools/export/make_test_models.py), query (plain and
// relational, built-in and LLM-fallback parsing), plan --from-text/--to-text,
// tokenize.
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/models/runtime.h"
#include "robohop/models/test_models.h"
#include "robohop/server/viewer_api.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {


// White wall with five blocks in a zigzag (Delaunay strip): red1 far left,
// green, yellow, red2, blue; red2 is the blue block's neighbour.
const cv::Rect kRed1(4, 20, 24, 24), kGreen(40, 76, 24, 24), kYellow(72, 20, 24, 24),
    kRed2(100, 76, 24, 24), kBlue(132, 20, 24, 24);

cv::Point2f Centre(const cv::Rect& r) { return {r.x + r.width / 2.f, r.y + r.height / 2.f}; }

cv::Point2f BoxCentre(const nlohmann::json& node) {
  const auto b = node["bbox"];
  return {b[0].get<float>() + b[2].get<float>() / 2, b[1].get<float>() + b[3].get<float>() / 2};
}

bool Near(cv::Point2f a, cv::Point2f b) { return std::abs(a.x - b.x) < 4 && std::abs(a.y - b.y) < 4; }

class ModelCli : public ::testing::Test {
 protected:
  std::string Images(int frames) {
    std::filesystem::create_directories(tmp_.path() / "images");
    for (int f = 0; f < frames; ++f) {
      cv::Mat image(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
      image(kRed1).setTo(cv::Scalar(0, 0, 255));
      image(kGreen).setTo(cv::Scalar(0, 255, 0));
      image(kYellow).setTo(cv::Scalar(0, 255, 255));
      image(kRed2).setTo(cv::Scalar(0, 0, 255));
      image(kBlue).setTo(cv::Scalar(255, 0, 0));
      cv::imwrite(tmp_.File("images/f" + std::to_string(10 + f) + ".png"), image);
    }
    return tmp_.File("images");
  }
  std::string Map(const std::string& dir, const std::string& extra) {
    const std::string map = tmp_.File("m.db");
    const CliRun r = RunRobohop("map " + Images(3) + " -o " + map + " --width 160 --describer dinov2 --describer-model " +
                              dir + "/dinov2_tiny --clip-model " + dir + "/clip_tiny " + extra + " --threads 1 --json",
                          tmp_);
    EXPECT_EQ(r.code, 0) << r.err;
    return map;
  }
  testing::TempDir tmp_;
};

TEST_F(ModelCli, PlainQueryRanksTheMatchingSegmentFirst) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const std::string map = Map(dir, "--remove-stuff --thing-labels red,green,blue,yellow");
  const CliRun r = RunRobohop("query " + map + " yellow --top 3 --json --draw " + tmp_.File("q.png"), tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  EXPECT_EQ(j["kind"], "text");
  ASSERT_EQ(j["results"].size(), 3u);
  for (const auto& x : j["results"]) {  // the three frames' yellow blocks
    EXPECT_TRUE(Near(BoxCentre(x), Centre(kYellow))) << x.dump();
    EXPECT_GT(x["score"].get<float>(), 0.99f);
  }
  EXPECT_FALSE(cv::imread(tmp_.File("q.png")).empty());
  const CliRun text = RunRobohop("query " + map + " yellow --top 1", tmp_);
  EXPECT_NE(text.out.find("1. node"), std::string::npos) << text.out;
}

TEST_F(ModelCli, RelationalQueryPicksTheTargetNearestTheReference) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const std::string map = Map(dir, "--remove-stuff --thing-labels red,green,blue,yellow");
  const CliRun r = RunRobohop("query " + map + " \"the closest red box to the blue box\" --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  EXPECT_EQ(j["kind"], "relational");
  EXPECT_EQ(j["parser"], "built-in");
  EXPECT_EQ(j["target"], "red box");
  EXPECT_EQ(j["reference"], "blue box");
  ASSERT_EQ(j["target_candidates"].size(), 3u);
  ASSERT_EQ(j["reference_candidates"].size(), 3u);
  // red1 comes first in the ranking (ties go to lower ids), but red2 is one
  // hop from a blue block.
  EXPECT_TRUE(Near(BoxCentre(j["target_candidates"][0]), Centre(kRed1))) << j.dump();
  ASSERT_TRUE(j["found"].get<bool>());
  EXPECT_TRUE(Near(BoxCentre(j["chosen"]["target"]), Centre(kRed2))) << j.dump();
  EXPECT_TRUE(Near(BoxCentre(j["chosen"]["reference"]), Centre(kBlue))) << j.dump();
  EXPECT_EQ(j["path_cost"], 1);
  EXPECT_EQ(j["path"].front(), j["chosen"]["target"]["node"]);
  EXPECT_EQ(j["path"].back(), j["chosen"]["reference"]["node"]);
  const CliRun text = RunRobohop("query " + map + " \"the closest red box to the blue box\"", tmp_);
  EXPECT_NE(text.out.find("target \"red box\", reference \"blue box\""), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("path:"), std::string::npos) << text.out;
}

TEST_F(ModelCli, LlmFailureFallsBackToTheBuiltInParserWithAWarning) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const std::string map = Map(dir, "--remove-stuff --thing-labels red,green,blue,yellow");
  const CliRun r = RunRobohop("query " + map + " \"the closest red box to the blue box\" --json --llm-timeout 2 "
                        "--llm http://127.0.0.1:1/v1",
                        tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  EXPECT_EQ(j["parser"], "built-in");
  EXPECT_NE(j["warning"].get<std::string>().find("LLM parse failed"), std::string::npos) << j.dump();
  EXPECT_TRUE(Near(BoxCentre(j["chosen"]["target"]), Centre(kRed2))) << j.dump();
}

// One query answerer (queries' AnswerQuery, report::QueryJson): `query
// --json` and the viewer's /api/query (ViewerApi without sockets, on the
// map's MapClip as `serve` opens it) give the same JSON object, every key,
// for a text and a relational query on a map that flags stuff (so both skip
// the wall). Python's QueryAnswer.to_dict() is compared with the CLI in
// python/tests/test_queries.py.
TEST_F(ModelCli, QueryJsonIsTheSameFromTheCliAndTheViewer) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const std::string map = Map(dir, "--flag-stuff --thing-labels red,green,blue,yellow");
  auto loaded = std::make_shared<const TopologicalMap>(LoadMap(map));
  server::ViewerHooks hooks;
  hooks.clip = std::make_shared<MapClip>(OpenMapClip(*loaded, map, "", Device::kCpu, false));
  ASSERT_FALSE(hooks.clip->stuff.empty());  // the wall is flagged
  hooks.query_map = map;
  const server::ViewerApi api(loaded, "m.db", {}, hooks);
  for (const auto& [text, top] : {std::pair<std::string, int>{"yellow", 3}, {"white", 2},
                                  {"the closest red box to the blue box", 5}}) {
    const CliRun r = RunRobohop("query " + map + " \"" + text + "\" --top " + std::to_string(top) + " --json", tmp_);
    ASSERT_EQ(r.code, 0) << r.err;
    const server::ApiResponse viewer = api.Handle("GET", "/api/query", {{"text", text}, {"top", std::to_string(top)}});
    ASSERT_EQ(viewer.status, 200) << viewer.body;
    EXPECT_EQ(nlohmann::json::parse(viewer.body), r.Json()) << text;
    EXPECT_EQ(r.Json()["kind"], text.find("closest") == std::string::npos ? "text" : "relational") << text;
  }
}

TEST_F(ModelCli, PlanBetweenTextEndpoints) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const std::string map = Map(dir, "--flag-stuff --thing-labels red,green,blue,yellow");
  const CliRun r = RunRobohop("plan " + map + " --from-text green --to-text blue --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.Json();
  EXPECT_EQ(j["status"], "found");
  EXPECT_TRUE(Near(BoxCentre(j["text_matches"]["from"]), Centre(kGreen))) << j.dump();
  EXPECT_TRUE(Near(BoxCentre(j["text_matches"]["to"]), Centre(kBlue))) << j.dump();
  EXPECT_EQ(j["nodes"].front()["node"], j["text_matches"]["from"]["node"]);
  // --flag-stuff kept the wall: "white" still finds a non-wall node unless
  // stuff is included.
  const CliRun wall = RunRobohop("query " + map + " white --top 1 --json", tmp_);
  ASSERT_EQ(wall.code, 0) << wall.err;
  const CliRun with = RunRobohop("query " + map + " white --top 1 --json --include-stuff", tmp_);
  ASSERT_EQ(with.code, 0) << with.err;
  EXPECT_GT(with.Json()["results"][0]["score"].get<float>(), 0.99f);
  EXPECT_LT(wall.Json()["results"][0]["score"].get<float>(), 0.99f);
  EXPECT_EQ(RunRobohop("plan " + map + " --from-text green --from 0 --to 1", tmp_).code, 2);  // usage
}

// navigate --goal-text: the goal is the map's best CLIP match of the text
// (the node `query` ranks first, the yellow block), and the loop runs on it.
TEST_F(ModelCli, NavigateToATextGoal) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const std::string map = Map(dir, "--remove-stuff --thing-labels red,green,blue,yellow");
  const CliRun q = RunRobohop("query " + map + " yellow --top 1 --json", tmp_);
  ASSERT_EQ(q.code, 0) << q.err;
  const auto best = q.Json()["results"][0];
  ASSERT_TRUE(Near(BoxCentre(best), Centre(kYellow))) << best.dump();
  const CliRun r = RunRobohop("navigate " + map + " --goal-text yellow --images " + tmp_.File("images") +
                                  " --max-steps 2 --json",
                              tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::size_t end = r.out.find_last_not_of('\n'), start = r.out.rfind('\n', end);
  const auto j = nlohmann::json::parse(r.out.substr(start == std::string::npos ? 0 : start + 1));  // the result line
  EXPECT_EQ(j["goal_node"], best["node"]) << j.dump();
  EXPECT_EQ(j["frames"], 2);
  // A text on a map without CLIP vectors, or with no CLIP model to encode it: refused, exit 1.
  const CliRun none = RunRobohop("navigate " + map + " --goal-text yellow --images " + tmp_.File("images") +
                                     " --clip-model " + tmp_.File("nowhere"),
                                 tmp_);
  EXPECT_EQ(none.code, 1) << none.err;
  EXPECT_NE(none.err.find("nowhere"), std::string::npos) << none.err;
}

TEST_F(ModelCli, MapWithoutClipVectorsSaysHowToBuildOne) {
  const std::string map = tmp_.File("plain.db");
  ASSERT_EQ(RunRobohop("map " + Images(2) + " -o " + map + " --json", tmp_).code, 0);
  const CliRun r = RunRobohop("query " + map + " sofa", tmp_);
  EXPECT_EQ(r.code, 1);
  if (!models::TorchEnabled()) {  // model commands say how to enable them
    EXPECT_NE(r.err.find("-DROBOHOP_WITH_TORCH=ON"), std::string::npos) << r.err;
    const CliRun m = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("d.db") +
                                    " --describer dinov2 --describer-model /nowhere",
                                tmp_);
    EXPECT_EQ(m.code, 1);
    EXPECT_NE(m.err.find("built without libtorch"), std::string::npos) << m.err;
    return;
  }
  EXPECT_NE(r.err.find(map + " has no CLIP vectors"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--clip-model"), std::string::npos) << r.err;
}

// The model backend is a plugin: commands that need no model run without
// it; a model command without it says how to get it, naming the variable
// (and, in a build with libtorch, the file it tried).
TEST_F(ModelCli, OnlyModelCommandsNeedThePlugin) {
  const std::string env = "ROBOHOP_TORCH_PLUGIN=/nonexistent/librobohop_torch.so";
  const std::string map = tmp_.File("plain.db");
  CliRun r = RunRobohopWithEnv(env, "map " + Images(2) + " -o " + map + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunRobohopWithEnv(env, "plan " + map + " --from-frame 0 --to-frame 1 --json", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["status"], "found");
  r = RunRobohopWithEnv(env, "map " + tmp_.File("images") + " -o " + tmp_.File("d.db") +
                                 " --describer dinov2 --describer-model /nowhere",
                        tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("ROBOHOP_TORCH_PLUGIN"), std::string::npos) << r.err;
  if (models::TorchEnabled()) EXPECT_NE(r.err.find("/nonexistent/librobohop_torch.so"), std::string::npos) << r.err;
}

TEST_F(ModelCli, TokenizeWithTheRealClipVocabulary) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const std::string vocab = shared + "/models/clip/bpe_simple_vocab_16e6.txt.gz";
  if (!std::filesystem::exists(vocab)) GTEST_SKIP() << vocab << " is absent";
  const CliRun r = RunRobohop("tokenize --vocab " + vocab + " \"a photo of a cat\" \"a diagram\"", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "49406 320 1125 539 320 2368 49407\n49406 320 22697 49407\n");
}

TEST_F(ModelCli, TokenizeFromAModelFolder) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  nlohmann::json ids;
  std::ifstream(dir + "/vocab.json") >> ids;
  const CliRun r = RunRobohop("tokenize --clip-model " + dir + "/clip_tiny red --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["texts"][0]["ids"], nlohmann::json({49406, ids["red"].get<int>(), 49407}));
  EXPECT_EQ(RunRobohop("tokenize red", tmp_).code, 2);  // usage: neither --vocab nor --clip-model
}

}  // namespace
}  // namespace robohop
