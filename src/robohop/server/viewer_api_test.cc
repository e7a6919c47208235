// The viewer API without sockets: every route on a small demo map, checked
// against the library (planner, report, masks), and the refusals.
#include "robohop/server/viewer_api.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/mapping/map_clip.h"
#include "robohop/planning/planner.h"
#include "robohop/queries/answer.h"
#include "robohop/queries/fake_text_encoder.h"
#include "robohop/report/query.h"
#include "robohop/report/report.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/testing.h"

namespace robohop::server {
namespace {

using Params = std::map<std::string, std::string>;

struct DemoMap {
  std::vector<cv::Mat> images;
  std::shared_ptr<const TopologicalMap> map;
};

const DemoMap& Demo() {
  static const DemoMap demo = [] {
    simulation::DemoSequenceOptions o;
    o.frames = 5;
    DemoMap d;
    d.images = simulation::RenderDemoSequence(o);
    d.map = std::make_shared<const TopologicalMap>(BuildMapFromImages(d.images, MapBuildOptions{}));
    return d;
  }();
  return demo;
}

Json Body(const ApiResponse& r) { return Json::parse(r.body); }

TEST(ViewerApiTest, InfoCountsTheMap) {
  const ViewerApi api(Demo().map, "demo.db", {});
  const ApiResponse r = api.Handle("GET", "/api/info", {});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type, "application/json");
  const Json j = Body(r);
  const TopologicalMap& m = *Demo().map;
  EXPECT_EQ(j["map"], "demo.db");
  EXPECT_EQ(j["frames"], m.NumFrames());
  EXPECT_EQ(j["nodes"], m.NumNodes());
  EXPECT_EQ(j["intra_edges"], m.CountEdges(EdgeType::kIntra));
  EXPECT_EQ(j["inter_edges"], m.CountEdges(EdgeType::kInter));
  EXPECT_EQ(j["has_clip"], false);
  EXPECT_EQ(j["descriptor_name"], m.descriptor_name);
  EXPECT_EQ(j["descriptor_dim"], m.descriptors.cols());
  EXPECT_EQ(j["frame_size"], Json::array({m.frames[0].width, m.frames[0].height}));
  // "descriptor" and "clip": the old names, kept for one release.
  EXPECT_EQ(j["descriptor"], m.descriptor_name);
  EXPECT_EQ(j["clip"], false);
  EXPECT_EQ(j["query"], false);
  ASSERT_EQ(j["frame_list"].size(), m.NumFrames());
  EXPECT_EQ(j["frame_list"][1]["width"], m.frames[1].width);
}

TEST(ViewerApiTest, FrameListsItsSegmentsAndEdges) {
  const ViewerApi api(Demo().map, "demo.db", {});
  const TopologicalMap& m = *Demo().map;
  const FrameId f(2);
  const Json j = Body(api.Handle("GET", "/api/frames/2", {}));
  const auto [first, end] = m.FrameNodes(f);
  ASSERT_EQ(j["segments"].size(), end.value - first.value);
  std::size_t intra = 0, inter = 0, degree_sum = 0;
  for (const Edge& e : m.edges) {
    const bool a = m.nodes[e.source.value].frame == f, b = m.nodes[e.target.value].frame == f;
    if (e.type == EdgeType::kIntra && a && b) ++intra;
    if (e.type == EdgeType::kInter) inter += int(a) + int(b);
  }
  for (const auto& s : j["segments"]) {
    const std::uint32_t n = s["node"];
    EXPECT_EQ(s["area"], m.segments[n].area);
    EXPECT_FLOAT_EQ(s["x"].get<float>(), m.nodes[n].x);
    degree_sum += s["inter_degree"].get<std::size_t>();
  }
  EXPECT_EQ(j["intra_edges"].size(), intra);
  EXPECT_EQ(j["inter_edges"].size(), inter);
  EXPECT_EQ(degree_sum, inter);
  EXPECT_GT(inter, 0u) << "the demo's frames are associated";
  for (const auto& e : j["inter_edges"]) {
    EXPECT_NE(e["frame"], 2);
    EXPECT_EQ(e["frame"], m.nodes[e["neighbor"].get<std::uint32_t>()].frame.value);
  }
}

// The demo map as two sessions (frames 0-2 "day", 3-4 "night"): the edges
// between them retyped cross-session, as a merge stores its links.
std::shared_ptr<const TopologicalMap> TwoSessionDemo() {
  TopologicalMap m = *Demo().map;
  for (Frame& f : m.frames) f.session = f.id.value >= 3 ? 1 : 0;
  m.sessions = {Session{.id = "0123456789abcdef0123456789abcdef", .name = "day", .descriptor_name = m.descriptor_name,
                        .descriptor_dim = m.descriptors.cols()},
                Session{.id = "fedcba9876543210fedcba9876543210", .name = "night",
                        .descriptor_name = m.descriptor_name, .descriptor_dim = m.descriptors.cols()}};
  for (Edge& e : m.edges)
    if (e.type == EdgeType::kInter &&
        m.frames[m.nodes[e.source.value].frame.value].session != m.frames[m.nodes[e.target.value].frame.value].session)
      e.type = EdgeType::kCrossSession;
  m.Validate();
  return std::make_shared<const TopologicalMap>(std::move(m));
}

// A merged map (issue 26): a frame's neighbours carry the stored edge's
// type and their session, its segments their cross-session degree, and
// /api/session_links lists the frame pairs the cross-session edges join.
TEST(ViewerApiTest, CrossSessionEdgesAreTypedAndListedByFramePair) {
  const auto map = TwoSessionDemo();
  const TopologicalMap& m = *map;
  ASSERT_GT(m.CountEdges(EdgeType::kCrossSession), 0u) << "the demo's frames 2 and 3 are associated";
  const ViewerApi api(map, "merged.db", {});
  const Json info = Body(api.Handle("GET", "/api/info", {}));
  ASSERT_EQ(info["sessions"].size(), 2u);
  EXPECT_EQ(info["sessions"][1]["name"], "night");
  EXPECT_EQ(info["cross_session_edges"], m.CountEdges(EdgeType::kCrossSession));
  EXPECT_EQ(info["frame_list"][3]["session"], 1);
  std::size_t cross_seen = 0;
  for (std::uint32_t f = 0; f < m.NumFrames(); ++f) {
    const Json j = Body(api.Handle("GET", "/api/frames/" + std::to_string(f), {}));
    EXPECT_EQ(j["session"]["index"], m.frames[f].session);
    std::size_t cross_degree = 0, inter_degree = 0;
    for (const auto& s : j["segments"]) {
      cross_degree += s["cross_session_degree"].get<std::size_t>();
      inter_degree += s["inter_degree"].get<std::size_t>();
    }
    std::size_t cross = 0, inter = 0;
    for (const auto& e : j["inter_edges"]) {
      const std::uint32_t other = m.nodes[e["neighbor"].get<std::uint32_t>()].frame.value;
      EXPECT_EQ(e["session"], m.frames[other].session);
      const bool across = m.frames[other].session != m.frames[f].session;
      EXPECT_EQ(e["type"], across ? "cross-session" : "inter");
      (across ? cross : inter) += 1;
    }
    EXPECT_EQ(cross, cross_degree);
    EXPECT_EQ(inter, inter_degree);
    cross_seen += cross;
  }
  EXPECT_EQ(cross_seen, 2 * m.CountEdges(EdgeType::kCrossSession));  // each edge from both frames
  const Json links = Body(api.Handle("GET", "/api/session_links", {}));
  EXPECT_EQ(links["sessions"], 2);
  EXPECT_EQ(links["edges"], m.CountEdges(EdgeType::kCrossSession));
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> want;
  for (const Edge& e : m.edges)
    if (e.type == EdgeType::kCrossSession) {
      const std::uint32_t a = m.nodes[e.source.value].frame.value, b = m.nodes[e.target.value].frame.value;
      ++want[{std::min(a, b), std::max(a, b)}];
    }
  ASSERT_EQ(links["pairs"].size(), want.size());
  std::size_t k = 0;
  for (const auto& [frames, edges] : want) {
    const Json& p = links["pairs"][k++];
    EXPECT_EQ(p["a"], frames.first);
    EXPECT_EQ(p["b"], frames.second);
    EXPECT_EQ(p["session_a"], 0);
    EXPECT_EQ(p["session_b"], 1);
    EXPECT_EQ(p["edges"], edges);
  }
  // One session: no pairs.
  const Json none = Body(ViewerApi(Demo().map, "demo.db", {}).Handle("GET", "/api/session_links", {}));
  EXPECT_EQ(none["edges"], 0);
  EXPECT_TRUE(none["pairs"].empty());
}

TEST(ViewerApiTest, LabelsAreTheMasks) {
  const ViewerApi api(Demo().map, "demo.db", {});
  const TopologicalMap& m = *Demo().map;
  const ApiResponse r = api.Handle("GET", "/api/frames/1/labels.png", {});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type, "image/png");
  const cv::Mat labels = DecodeImage({r.body.begin(), r.body.end()}, "labels");
  ASSERT_EQ(labels.cols, m.frames[1].width);
  ASSERT_EQ(labels.rows, m.frames[1].height);
  const auto [first, end] = m.FrameNodes(FrameId(1));
  std::vector<cv::Mat> masks;
  for (std::uint32_t n = first.value; n < end.value; ++n) masks.push_back(DecodeMask(m.segments[n].mask));
  int labelled = 0;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const cv::Vec3b p = labels.at<cv::Vec3b>(y, x);  // B, G, R
      EXPECT_EQ(p[0], 0);
      const int label = p[2] + 256 * p[1];
      if (label == 0) continue;
      ++labelled;
      ASSERT_LE(label, int(masks.size()));
      EXPECT_TRUE(masks[label - 1].at<std::uint8_t>(y, x)) << x << "," << y;
    }
  EXPECT_GT(labelled, labels.rows * labels.cols / 2);
  const ApiResponse image = api.Handle("GET", "/api/frames/1/image.png", {});
  ASSERT_EQ(image.status, 200);
  EXPECT_EQ(DecodeImage({image.body.begin(), image.body.end()}, "image").size(), labels.size());
  EXPECT_EQ(api.Handle("GET", "/api/frames/1/figure.png", {}).status, 200);
}

TEST(ViewerApiTest, PlanIsThePlannersInEveryMode) {
  const ViewerApi api(Demo().map, "demo.db", {});
  const TopologicalMap& m = *Demo().map;
  const std::uint32_t to = static_cast<std::uint32_t>(m.NumNodes() - 1);
  for (PlanMode mode : {PlanMode::kIntraDt, PlanMode::kIntraAll, PlanMode::kDaAll}) {
    const Planner planner(m, mode);
    const Json want = report::PlanJson(m, planner.Plan({NodeId(0)}, {NodeId(to)}), mode);
    Json got = Body(api.Handle("GET", "/api/plan", {{"from", "0"}, {"to", std::to_string(to)}, {"mode", PlanModeName(mode)}}));
    ASSERT_TRUE(got.contains("frames")) << got;
    EXPECT_EQ(got["frames"].front(), 0);
    got.erase("frames");
    EXPECT_EQ(got, want) << PlanModeName(mode);
  }
  // Frames: the cheapest pair over all their nodes.
  const Planner planner(m, PlanMode::kIntraDt);
  const Json want = report::PlanJson(
      m, planner.Plan(planner.NodesOfFrame(FrameId(0)), planner.NodesOfFrame(FrameId(4))), PlanMode::kIntraDt);
  Json got = Body(api.Handle("GET", "/api/plan", {{"from_frame", "0"}, {"to_frame", "4"}}));
  got.erase("frames");
  EXPECT_EQ(got, want);
  const ApiResponse png = api.Handle("GET", "/api/plan.png", {{"from_frame", "0"}, {"to_frame", "4"}});
  EXPECT_EQ(png.status, 200);
  EXPECT_EQ(png.content_type, "image/png");
}

TEST(ViewerApiTest, RefusesMalformedRequestsWithJson) {
  const ViewerApi api(Demo().map, "demo.db", {});
  struct Case {
    std::string method, path;
    Params params;
    int status;
  };
  const std::vector<Case> cases = {
      {"GET", "/api/frames/5", {}, 404},             // out of range
      {"GET", "/api/frames/-1", {}, 400},
      {"GET", "/api/frames/01", {}, 400},            // no leading zeros
      {"GET", "/api/frames/99999999999", {}, 400},
      {"GET", "/api/frames/1x", {}, 400},
      {"GET", "/api/frames/1/mask.png", {}, 404},
      {"GET", "/api/frames/1/../../../etc/passwd", {}, 404},
      {"GET", "/../../etc/passwd", {}, 404},
      {"GET", "/api/../../etc/passwd", {}, 404},
      {"GET", "/etc/passwd", {}, 404},
      {"GET", "/index.html/..", {}, 404},
      {"GET", "/api/nothing", {}, 404},
      {"GET", "relative", {}, 400},
      {"GET", "/api/plan", {}, 400},
      {"GET", "/api/plan", {{"from", "0"}}, 400},
      {"GET", "/api/plan", {{"from", "0"}, {"from_frame", "0"}, {"to", "1"}}, 400},
      {"GET", "/api/plan", {{"from", "0"}, {"to", "1"}, {"mode", "fastest"}}, 400},
      {"GET", "/api/plan", {{"from", "0"}, {"to", "100000"}}, 404},
      {"GET", "/api/plan", {{"from", "zero"}, {"to", "1"}}, 400},
      {"GET", "/api/query", {{"text", "sofa"}}, 400},  // no CLIP vectors
      {"POST", "/api/info", {}, 405},
      {"DELETE", "/api/frames/1", {}, 405},
      {"GET", "/api/localize", {}, 405},
      {"POST", "/api/localize", {}, 400},            // no body
      {"GET", "/api/replay/0.png", {}, 404},         // no replay
  };
  for (const Case& c : cases) {
    const ApiResponse r = api.Handle(c.method, c.path, c.params);
    EXPECT_EQ(r.status, c.status) << c.method << " " << c.path << ": " << r.body;
    EXPECT_EQ(r.content_type, "application/json") << c.path;
    EXPECT_TRUE(Body(r).contains("error")) << c.path;
  }
  EXPECT_NE(Body(api.Handle("GET", "/api/query", {{"text", "sofa"}}))["error"].get<std::string>().find("CLIP"),
            std::string::npos);
}

TEST(ViewerApiTest, ServesTheEmbeddedPage) {
  const ViewerApi api(Demo().map, "demo.db", {});
  const ApiResponse page = api.Handle("GET", "/", {});
  ASSERT_EQ(page.status, 200);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("<canvas"), std::string::npos);
  EXPECT_EQ(api.Handle("GET", "/viewer.js", {}).content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(api.Handle("GET", "/viewer.css", {}).status, 200);
}

TEST(ViewerApiTest, LocalizesAnUploadedFrame) {
  ViewerOptions o;
  o.max_upload_bytes = 1 << 20;
  const ViewerApi api(Demo().map, "demo.db", o);
  const std::vector<std::uint8_t> png = EncodePng(Demo().images[3]);
  const ApiResponse r = api.Handle("POST", "/api/localize", {}, std::string(png.begin(), png.end()));
  ASSERT_EQ(r.status, 200) << r.body;
  const Json j = Body(r);
  ASSERT_FALSE(j["frame"].is_null()) << j;
  EXPECT_NEAR(j["frame"].get<int>(), 3, 1);
  EXPECT_GT(j["matches"].size(), 0u);
  EXPECT_EQ(api.Handle("POST", "/api/localize", {}, "not an image at all").status, 400);
  EXPECT_EQ(api.Handle("POST", "/api/localize", {}, std::string((1 << 20) + 1, 'x')).status, 413);
  // A header claiming more pixels than allowed is refused before decoding.
  ViewerOptions tiny = o;
  tiny.max_upload_pixels = 100;
  const ViewerApi small(Demo().map, "demo.db", tiny);
  const ApiResponse big = small.Handle("POST", "/api/localize", {}, std::string(png.begin(), png.end()));
  EXPECT_EQ(big.status, 400);
  EXPECT_NE(big.body.find("larger than"), std::string::npos) << big.body;
}

// An upload that does not scale to the map's frame size is refused naming
// both sizes (RequireMapSize, as `localize`), not stretched; a scale of it
// is localized.
TEST(ViewerApiTest, RefusesAnUploadOfAnotherAspect) {
  const ViewerApi api(Demo().map, "demo.db", ViewerOptions{});
  const cv::Mat& frame = Demo().images[3];
  const Frame& f0 = Demo().map->frames[0];
  const std::string map_size = std::to_string(f0.width) + "x" + std::to_string(f0.height);
  cv::Mat thin, tall, twice;
  cv::resize(frame, thin, {1, 300});
  cv::resize(frame, tall, {frame.cols, frame.rows * 2});
  cv::resize(frame, twice, {frame.cols * 2, frame.rows * 2});
  for (const cv::Mat& image : {thin, tall}) {
    const std::vector<std::uint8_t> png = EncodePng(image);
    const ApiResponse r = api.Handle("POST", "/api/localize", {}, std::string(png.begin(), png.end()));
    EXPECT_EQ(r.status, 400) << r.body;
    const std::string error = Body(r)["error"];
    EXPECT_NE(error.find(std::to_string(image.cols) + "x" + std::to_string(image.rows)), std::string::npos) << error;
    EXPECT_NE(error.find(map_size), std::string::npos) << error;
  }
  const std::vector<std::uint8_t> png = EncodePng(twice);
  EXPECT_EQ(api.Handle("POST", "/api/localize", {}, std::string(png.begin(), png.end())).status, 200);
}

// /api/query is queries' AnswerQuery written by report::QueryJson, on the
// MapClip the front end gives (here a fake encoder and stuff flags): the
// same object as computed directly, both kinds, and the refusals.
TEST(ViewerApiTest, QueriesAreTheLibrarysAnswerAsJson) {
  auto map = std::make_shared<TopologicalMap>(*Demo().map);
  Matrix clip(static_cast<Eigen::Index>(map->NumNodes()), 3);
  for (Eigen::Index i = 0; i < clip.rows(); ++i) clip.row(i) << std::cos(0.37f * i), std::sin(0.37f * i), 0.5f;
  map->clip = clip;
  auto encoder = std::make_unique<testing::FakeTextEncoder>(3);
  encoder->Add("red", {1, 0, 0.5f});
  encoder->Add("blue", {0, 1, 0.5f});
  auto mc = std::make_shared<MapClip>();
  mc->encoder = std::move(encoder);
  mc->stuff.assign(map->NumNodes(), false);
  mc->stuff[0] = true;
  mc->model_dir = "models/clip_tiny";
  ViewerHooks hooks;
  hooks.clip = mc;
  hooks.query_map = "maps/demo.db";
  const ViewerApi api(map, "demo.db", {}, hooks);
  EXPECT_EQ(Body(api.Handle("GET", "/api/info", {}))["query"], true);
  testing::FakeTextEncoder direct(3);
  direct.Add("red", {1, 0, 0.5f});
  direct.Add("blue", {0, 1, 0.5f});
  for (const auto& [text, top] : {std::pair<std::string, int>{"red", 7}, {"the closest red to the blue", 5}}) {
    const ApiResponse r = api.Handle("GET", "/api/query", {{"text", text}, {"top", std::to_string(top)}});
    ASSERT_EQ(r.status, 200) << r.body;
    QueryRequest request;
    request.text = text;
    request.top = top;
    QueryAnswer want = AnswerQuery(*map, direct, &mc->stuff, request);
    want.map = "maps/demo.db";
    want.clip_model = "models/clip_tiny";
    EXPECT_EQ(Body(r), report::QueryJson(*map, want)) << text;
  }
  const Json text = Body(api.Handle("GET", "/api/query", {{"text", "red"}, {"top", "7"}}));
  EXPECT_EQ(text["kind"], "text");
  EXPECT_EQ(text["results"].size(), 7u);
  for (const Json& x : text["results"]) EXPECT_NE(x["node"], 0);  // flagged stuff
  EXPECT_EQ(Body(api.Handle("GET", "/api/query", {{"text", "the closest red to the blue"}}))["kind"], "relational");
  EXPECT_EQ(api.Handle("GET", "/api/query", {{"text", "red"}, {"top", "0"}}).status, 400);
  EXPECT_EQ(api.Handle("GET", "/api/query", {{"text", "red"}, {"top", "101"}}).status, 400);
  EXPECT_EQ(api.Handle("GET", "/api/query", {{"text", "red"}, {"top", "100"}}).status, 200);
  EXPECT_EQ(api.Handle("GET", "/api/query", {}).status, 400);
  const ApiResponse unknown = api.Handle("GET", "/api/query", {{"text", "sofa"}});  // the encoder fails
  EXPECT_EQ(unknown.status, 400);
  EXPECT_EQ(Body(unknown)["error"], "fake encoder: unknown text 'sofa'");
}

TEST(ViewerApiTest, ReplaysARecordedRunByStepOnly) {
  const testing::TempDir tmp;
  const std::vector<std::uint8_t> png = EncodePng(Demo().images[0]);
  for (const char* name : {"frame_00000.png", "frame_00001.png"}) {
    std::ofstream(tmp.File(name), std::ios::binary).write(reinterpret_cast<const char*>(png.data()), png.size());
  }
  std::ofstream(tmp.File("run.json")) << R"({"goal_node": 7, "reason": "goal reached", "commands": [{"step": 0}, {"step": 1}]})";
  ViewerHooks hooks;
  hooks.replay_dir = tmp.path();
  const ViewerApi api(Demo().map, "demo.db", {}, hooks);
  const Json j = Body(api.Handle("GET", "/api/replay", {}));
  EXPECT_EQ(j["steps"], 2);
  EXPECT_EQ(j["commands"].size(), 2u);
  EXPECT_EQ(j["goal_node"], 7);
  const ApiResponse frame = api.Handle("GET", "/api/replay/1.png", {});
  ASSERT_EQ(frame.status, 200);
  EXPECT_EQ(frame.body, std::string(png.begin(), png.end()));
  EXPECT_EQ(api.Handle("GET", "/api/replay/2.png", {}).status, 404);
  EXPECT_EQ(api.Handle("GET", "/api/replay/run.json", {}).status, 404);
  EXPECT_EQ(api.Handle("GET", "/api/replay/frame_00000.png", {}).status, 400);
  hooks.replay_dir = tmp.File("missing");
  EXPECT_THROW(ViewerApi(Demo().map, "demo.db", {}, hooks), robohop::Error);
}

TEST(ViewerApiTest, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(ViewerOptions{}.IsValid(&why)) << why;
  ViewerOptions bad;
  bad.max_upload_bytes = 0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_upload_bytes"), std::string::npos);
}

}  // namespace
}  // namespace robohop::server
