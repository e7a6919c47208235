// The typed results of map, info, localize, draw, export, query, tokenize
// and options (issue 25 item 3): each Run* returns a report whose fields
// hold what the command did; ResultJson writes the JSON and Format* the
// text from those fields.
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/cli/commands.h"
#include "robohop/cli/model_commands.h"
#include "robohop/cli/navigation_commands.h"
#include "robohop/models/runtime.h"
#include "robohop/models/test_models.h"
#include "robohop/report/query.h"
#include "robohop/report/report.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop::cli {
namespace {

class TypedResults : public ::testing::Test {
 protected:
  // The demo sequence's first `frames` images in tmp/<folder>/f10.png, ...
  std::string Images(int frames, int first = 0, const std::string& folder = "images") {
    simulation::DemoSequenceOptions demo;
    demo.frames = first + frames;
    const auto images = simulation::RenderDemoSequence(demo);
    std::filesystem::create_directories(tmp_.path() / folder);
    for (int i = first; i < first + frames; ++i)
      cv::imwrite(tmp_.File(folder + "/f" + std::to_string(10 + i) + ".png"), images[i]);
    return tmp_.File(folder);
  }
  MapReport Map(int frames) {
    MapCommand c;
    c.inputs = {Images(frames)};
    c.output = tmp_.File("m.db");
    c.progress = false;
    return RunMap(c);
  }
  testing::TempDir tmp_;
};

TEST_F(TypedResults, MapReportsTheMapWrittenAndTheFramesAdded) {
  const MapReport r = Map(4);
  EXPECT_EQ(r.map, tmp_.File("m.db"));
  EXPECT_EQ(r.added_frames, 4u);
  EXPECT_TRUE(r.bag.empty());
  EXPECT_TRUE(r.bag_frames.empty());
  const TopologicalMap map = LoadMap(r.map);
  EXPECT_EQ(r.summary.frames, 4u);
  EXPECT_EQ(r.summary.nodes, map.NumNodes());
  EXPECT_EQ(r.summary.intra_edges + r.summary.inter_edges, map.edges.size());
  EXPECT_EQ(r.summary.descriptor_name, map.descriptor_name);
  // The JSON: the summary's keys, then what map adds; no bag keys.
  const Json j = ResultJson(r);
  const Json summary = report::MapSummaryJson(report::Summarize(map));
  for (const auto& [key, value] : summary.items()) EXPECT_EQ(j[key], value) << key;
  EXPECT_EQ(j["added_frames"], 4);
  EXPECT_EQ(j["map"], r.map);
  EXPECT_FALSE(j.contains("bag_frames"));
  EXPECT_EQ(FormatMap(r), fmt::format("{}: 4 frames (4 added), {} nodes, {} intra-image and {} inter-image edges\n",
                                      r.map, map.NumNodes(), r.summary.intra_edges, r.summary.inter_edges));
  EXPECT_EQ(FormatMap(j), FormatMap(r));  // the demo's map text, from its JSON

  // --append: the frames this run added, the summary of the whole map.
  MapCommand more;
  more.inputs = {Images(2, 4, "more")};
  more.output = r.map;
  more.append = true;
  more.progress = false;
  const MapReport appended = RunMap(more);
  EXPECT_EQ(appended.added_frames, 2u);
  EXPECT_EQ(appended.summary.frames, 6u);
  EXPECT_GT(appended.summary.nodes, r.summary.nodes);
}

TEST_F(TypedResults, MapReportOfABagListsWhereEachFrameCameFrom) {
  MapReport r;
  r.map = "drive.db";
  r.bag = "drive.bag";
  r.topic = "/camera/image";
  r.every = 3;
  r.bag_frames = {{0, 0, 100.0}, {1, 3, 101.5}};
  const Json j = ResultJson(r);
  EXPECT_EQ(j["bag"], "drive.bag");
  EXPECT_EQ(j["topic"], "/camera/image");
  EXPECT_EQ(j["every"], 3);
  EXPECT_EQ(j["bag_frames"], Json::parse(R"([{"frame": 0, "index": 0, "stamp": 100.0},
                                               {"frame": 1, "index": 3, "stamp": 101.5}])"));
}

TEST_F(TypedResults, InfoCountsDegreesFromTheMap) {
  // Frame 0 holds nodes 0-2, frame 1 nodes 3-4; intra (0,1), (1,2), inter (1,3):
  // intra degrees 1,2,1,0,0; inter degrees 0,1,0,1,0; node 4 isolated;
  // nodes 0, 2, 4 without an inter edge.
  TopologicalMap map = testing::MakeTestMap({.frames = 2, .nodes_per_frame = 1});
  map.nodes.clear();
  map.segments.clear();
  for (std::uint32_t i = 0; i < 5; ++i) {
    map.nodes.push_back({NodeId(i), FrameId(i < 3 ? 0 : 1), i < 3 ? i : i - 3, 1.f, 1.f});
    map.segments.push_back(Segment{});
  }
  map.descriptors = Matrix::Identity(5, map.descriptors.cols());
  map.clip.reset();
  map.keypoints.clear();
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kIntra),
               MakeEdge(NodeId(1), NodeId(3), EdgeType::kInter, 0.9f)};
  const std::string path = tmp_.File("known.db");
  SaveNewMap(map, path);
  const InfoReport r = RunInfo({path});
  EXPECT_EQ(r.map, path);
  EXPECT_EQ(r.summary.schema_version, kMapSchemaVersion);  // the file's
  EXPECT_EQ(r.summary.nodes, 5u);
  EXPECT_EQ(r.nodes_per_frame.min, 2u);
  EXPECT_EQ(r.nodes_per_frame.max, 3u);
  EXPECT_DOUBLE_EQ(r.nodes_per_frame.mean, 2.5);
  EXPECT_EQ(r.intra_degree.min, 0u);
  EXPECT_EQ(r.intra_degree.max, 2u);
  EXPECT_DOUBLE_EQ(r.intra_degree.mean, 0.8);
  EXPECT_EQ(r.inter_degree.max, 1u);
  EXPECT_DOUBLE_EQ(r.inter_degree.mean, 0.4);
  EXPECT_EQ(r.isolated_nodes, 1u);
  EXPECT_EQ(r.nodes_without_inter_edges, 3u);
  const Json j = ResultJson(r);
  EXPECT_EQ(j["schema_version"], kMapSchemaVersion);
  EXPECT_EQ(j["nodes_per_frame"]["max"], 3);
  EXPECT_EQ(j["inter_degree"]["mean"], 0.4);
  EXPECT_EQ(j["nodes_without_inter_edges"], 3);
  const std::string text = FormatInfo(r);
  EXPECT_NE(text.find(fmt::format("schema version   {}\n", kMapSchemaVersion)), std::string::npos) << text;
  EXPECT_NE(text.find("nodes            5\n"), std::string::npos) << text;
  EXPECT_NE(text.find("isolated nodes   1\n"), std::string::npos) << text;
  // An empty map's statistics are zero.
  EXPECT_EQ(ResultJson(InfoReport{})["intra_degree"], Json::parse(R"({"min": 0, "max": 0, "mean": 0.0})"));
}

TEST_F(TypedResults, LocalizeReportsEachImageAndTheOptionsUsed) {
  const MapReport mapped = Map(4);
  LocalizeCommand c;
  c.map = mapped.map;
  c.images = {tmp_.File("images/f12.png"), tmp_.File("images/f11.png")};
  c.progress = false;
  const LocalizeReport r = RunLocalize(c);
  EXPECT_EQ(r.map, mapped.map);
  // No --threshold: the map's descriptor's default.
  const TopologicalMap map = LoadMap(mapped.map);
  EXPECT_EQ(r.options.match_threshold, LocalizerOptionsForMap(BuildOptionsOf(map), {}).match_threshold);
  EXPECT_EQ(r.options.layers, LocalizerOptions{}.layers);
  ASSERT_EQ(r.images.size(), 2u);
  ASSERT_TRUE(r.images[0].frame.has_value());
  EXPECT_EQ(r.images[0].frame->value, 2u);
  ASSERT_TRUE(r.images[1].frame.has_value());
  EXPECT_EQ(r.images[1].frame->value, 1u);
  EXPECT_EQ(r.images[0].path, c.images[0]);
  const Json j = ResultJson(r);
  EXPECT_EQ(j["images"][1], report::LocalizationJson(r.images[1]));
  EXPECT_EQ(j["layers"], r.options.layers);
  EXPECT_EQ(FormatLocalize(r).substr(0, c.images[0].size() + 9), c.images[0] + ": frame 2");
  // A typed image that matched nothing.
  LocalizeReport none;
  none.images.push_back({.path = "x.png", .segments = 7});
  EXPECT_EQ(FormatLocalize(none), "x.png: not localized (0 of 7 segments matched)\n");
  // A map of several sessions: the text names the one an image localized in.
  LocalizeReport merged;
  merged.sessions = 2;
  QueryLocalization y;
  y.path = "y.png";
  y.frame = FrameId(7);
  y.votes = 3;
  y.segments = 4;
  y.session = 1;
  y.session_name = "night";
  merged.images.push_back(y);
  EXPECT_EQ(FormatLocalize(merged), "y.png: frame 7 in session night (3 votes; 0 of 4 segments matched)\n");
  merged.sessions = 1;
  EXPECT_EQ(FormatLocalize(merged), "y.png: frame 7 (3 votes; 0 of 4 segments matched)\n");
}

TEST_F(TypedResults, DrawReportsTheFigureAndThePlanDrawn) {
  const MapReport mapped = Map(4);
  DrawCommand c;
  c.map = mapped.map;
  c.output = tmp_.File("f.png");
  c.frame_a = 1;
  const DrawReport frame = RunDraw(c);
  EXPECT_EQ(frame.kind, DrawCommand::Kind::kFrame);
  EXPECT_EQ(frame.output, c.output);
  EXPECT_FALSE(cv::imread(c.output).empty());
  EXPECT_EQ(ResultJson(frame), Json::parse(fmt::format(R"({{"output": "{}", "figure": "frame"}})", c.output)));
  EXPECT_EQ(FormatDraw(frame), "frame figure written to " + c.output + "\n");

  c.kind = DrawCommand::Kind::kPlan;
  c.output = tmp_.File("p.png");
  c.endpoints.from_frame = 0;
  c.endpoints.to_frame = 3;
  c.mode = PlanMode::kIntraAll;
  const DrawReport plan = RunDraw(c);
  EXPECT_EQ(plan.kind, DrawCommand::Kind::kPlan);
  ASSERT_NE(plan.graph, nullptr);
  EXPECT_EQ(plan.mode, PlanMode::kIntraAll);
  ASSERT_EQ(plan.plan.status, PlanResult::Status::kFound);
  EXPECT_EQ(plan.graph->nodes[plan.plan.nodes.front().value].frame.value, 0u);
  EXPECT_EQ(plan.graph->nodes[plan.plan.nodes.back().value].frame.value, 3u);
  const Json j = ResultJson(plan);
  EXPECT_EQ(j["figure"], "plan");
  EXPECT_EQ(j["plan"], report::PlanJson(*plan.graph, plan.plan, PlanMode::kIntraAll));
  EXPECT_FALSE(j.contains("pano"));
  EXPECT_EQ(FormatDraw(plan), "plan figure written to " + c.output + "\n");
  DrawReport pano = plan;
  pano.pano = "split/pano.json";
  EXPECT_EQ(ResultJson(pano)["figure"], "pano plan");
  EXPECT_EQ(ResultJson(pano)["pano"], "split/pano.json");
}

TEST_F(TypedResults, ExportReportsTheFileWritten) {
  const MapReport mapped = Map(3);
  ExportCommand c;
  c.map = mapped.map;
  c.output = tmp_.File("m.graphml");
  const ExportReport r = RunExport(c);
  EXPECT_EQ(r.map, mapped.map);
  EXPECT_EQ(r.output, tmp_.File("m.graphml"));
  EXPECT_EQ(r.format, ExportFormat::kGraphml);
  EXPECT_EQ(r.nodes, mapped.summary.nodes);
  EXPECT_EQ(r.edges, mapped.summary.intra_edges + mapped.summary.inter_edges);
  EXPECT_EQ(r.bytes, std::filesystem::file_size(r.output));
  const Json j = ResultJson(r);
  EXPECT_EQ(j["format"], "graphml");
  EXPECT_EQ(j["bytes"], r.bytes);
  EXPECT_EQ(FormatExport(r), fmt::format("{}: {} nodes and {} edges written as graphml to {} ({} bytes)\n", r.map,
                                         r.nodes, r.edges, r.output, r.bytes));
}

// FormatQuery reads the typed answer: ranks, nodes' frames and segments
// from the map, the chosen pair and the path; the JSON is report::QueryJson.
TEST(TypedQuery, TextAndJsonFromTheTypedAnswer) {
  testing::TestMapOptions o;
  o.frames = 2;
  QueryReport r;
  r.graph = std::make_shared<const TopologicalMap>(testing::MakeTestMap(o));  // 3 nodes per frame
  r.answer.map = "m.db";
  r.answer.query = "red";
  r.answer.results = {{NodeId(4), 0.5f}, {NodeId(0), 0.25f}};
  EXPECT_EQ(FormatQuery(r), "\"red\": 2 best matching nodes\n"
                            "  1. node 4 (frame 1, segment 1) score 0.500\n"
                            "  2. node 0 (frame 0, segment 0) score 0.250\n");
  r.figure = "q.png";
  EXPECT_EQ(ResultJson(r)["figure"], "q.png");
  Json without_figure = ResultJson(r);
  without_figure.erase("figure");
  EXPECT_EQ(without_figure, report::QueryJson(*r.graph, r.answer));

  r.figure.clear();
  r.answer.kind = QueryKind::kRelational;
  r.answer.parser = QueryParser::kLlm;
  r.answer.warning = "slow";
  r.answer.relational = {"chair", "door"};
  r.answer.search.target_candidates = {{NodeId(1), 0.75f}};
  r.answer.search.reference_candidates = {{NodeId(5), 0.125f}};
  EXPECT_EQ(FormatQuery(r), "warning: slow\n"
                            "relational query (llm parser): target \"chair\", reference \"door\"\n"
                            "target candidates:\n  1. node 1 (frame 0, segment 1) score 0.750\n"
                            "reference candidates:\n  1. node 5 (frame 1, segment 2) score 0.125\n"
                            "no target candidate reaches a reference candidate\n");
  EXPECT_EQ(ResultJson(r)["found"], false);
  r.answer.search.found = true;
  r.answer.search.target = NodeId(1);
  r.answer.search.reference = NodeId(5);
  r.answer.search.path = {NodeId(1), NodeId(2), NodeId(5)};
  r.answer.search.path_cost = 1;
  const std::string text = FormatQuery(r);
  EXPECT_NE(text.find("chosen: node 1 (frame 0) near reference node 5 (frame 1), 1 intra-image hops\npath: 1 2 5\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(ResultJson(r)["path"], Json({1, 2, 5}));
}

// The same through the CLIP test model: RunQuery's answer is the library's.
TEST(TypedQuery, RunQueryAnswersOnTheMap) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  testing::TempDir tmp;
  // Two colour blocks on white (the CLIP test model knows colour names).
  std::filesystem::create_directories(tmp.path() / "images");
  for (int f = 0; f < 2; ++f) {
    cv::Mat image(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
    image(cv::Rect(20, 40, 30, 30)).setTo(cv::Scalar(0, 255, 255));   // yellow
    image(cv::Rect(100, 40, 30, 30)).setTo(cv::Scalar(255, 0, 0));     // blue
    cv::imwrite(tmp.File("images/f" + std::to_string(f) + ".png"), image);
  }
  const std::string map = tmp.File("m.db");
  const CliRun built = RunRobohop("map " + tmp.File("images") + " -o " + map +
                                      " --width 160 --describer dinov2 --describer-model " + dir +
                                      "/dinov2_tiny --clip-model " + dir + "/clip_tiny --threads 1",
                                  tmp);
  ASSERT_EQ(built.code, 0) << built.err;
  QueryCommand c;
  c.map = map;
  c.text = "yellow";
  c.top = 2;
  c.draw_path = tmp.File("q.png");
  const QueryReport r = RunQuery(c);
  ASSERT_NE(r.graph, nullptr);
  EXPECT_EQ(r.answer.map, map);
  EXPECT_FALSE(r.answer.clip_model.empty());  // the map's
  EXPECT_EQ(r.answer.kind, QueryKind::kText);
  ASSERT_EQ(r.answer.results.size(), 2u);
  EXPECT_GE(r.answer.results[0].score, r.answer.results[1].score);
  EXPECT_EQ(r.figure, c.draw_path);
  EXPECT_FALSE(cv::imread(r.figure).empty());
  const CliRun text = RunRobohop("query " + map + " yellow --top 2 --draw " + tmp.File("q.png"), tmp);
  EXPECT_EQ(text.out, FormatQuery(r));
  const CliRun json = RunRobohop("query " + map + " yellow --top 2 --draw " + tmp.File("q.png") + " --json", tmp);
  EXPECT_EQ(json.Json(), ResultJson(r));
}

TEST(TypedTokenize, IdsPerText) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  Json vocab;
  std::ifstream(dir + "/vocab.json") >> vocab;
  TokenizeCommand c;
  c.texts = {"red", "blue"};
  c.clip_model = dir + "/clip_tiny";
  const TokenizeReport r = RunTokenize(c);
  EXPECT_FALSE(r.vocab.empty());
  ASSERT_EQ(r.texts.size(), 2u);
  EXPECT_EQ(r.texts[0].text, "red");
  EXPECT_EQ(r.texts[0].ids, (std::vector<int>{49406, vocab["red"].get<int>(), 49407}));
  EXPECT_EQ(r.texts[1].ids, (std::vector<int>{49406, vocab["blue"].get<int>(), 49407}));
  EXPECT_EQ(ResultJson(r)["texts"][1], Json({{"text", "blue"}, {"ids", r.texts[1].ids}}));
  EXPECT_EQ(ResultJson(r)["vocab"], r.vocab);
  EXPECT_EQ(FormatTokenize(r), fmt::format("49406 {} 49407\n49406 {} 49407\n", vocab["red"].get<int>(),
                                           vocab["blue"].get<int>()));
}

TEST(TypedOptions, GroupsOfDeclaredFields) {
  const OptionsReport r = RunOptions();
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].group, "navigation map");
  EXPECT_EQ(r.groups[1].group, "controller");
  const auto map_fields = fields::Infos(navigation::NavigationMapOptions{});
  const auto controller_fields = fields::Infos(navigation::NavigatorOptions{});
  ASSERT_EQ(r.groups[0].options.size(), map_fields.size());
  ASSERT_EQ(r.groups[1].options.size(), controller_fields.size());
  for (std::size_t i = 0; i < map_fields.size(); ++i) EXPECT_EQ(r.groups[0].options[i].name, map_fields[i].name);
  const Json j = ResultJson(r);
  ASSERT_EQ(j["options"].size(), map_fields.size() + controller_fields.size());
  EXPECT_EQ(j["options"][0]["group"], "navigation map");
  EXPECT_EQ(j["options"][map_fields.size()]["group"], "controller");
  EXPECT_EQ(j["options"][map_fields.size()]["name"], controller_fields[0].name);
  const std::string text = FormatOptions(r);
  EXPECT_EQ(text.rfind("navigation map options (", 0), 0u) << text;
  EXPECT_NE(text.find("\ncontroller options ("), std::string::npos) << text;
}

}  // namespace
}  // namespace robohop::cli
