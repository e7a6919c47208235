// Renders the three figures on a map built by hand from the demo sequence's
// ground-truth instance masks (one segment per visible object, intra edges to
// the nearest neighbours, inter edges along each object's track) and a plan
// that follows an object until it leaves the view, then hops. The figures go
// to $ROBOHOP_VIS_DEMO_DIR (vis_frame.png, vis_matches.png, vis_plan.png)
// when that is set, for people to look at.
#include <algorithm>
#include <cstdlib>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/testing.h"
#include "robohop/visualization/draw.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

constexpr int kMinArea = 150;  // px

struct DemoMap {
  TopologicalMap map;
  std::vector<std::map<int, NodeId>> node_of;  // per frame: object id -> node
};

DemoMap BuildDemoMap(const std::vector<cv::Mat>& masks) {
  DemoMap d;
  for (const cv::Mat& ids : masks) {
    testing::AddFrame(d.map, ids.size());
    d.node_of.emplace_back();
    double max_id;
    cv::minMaxLoc(ids, nullptr, &max_id);
    for (int id = 1; id <= static_cast<int>(max_id); ++id) {
      const cv::Mat mask = ids == id;
      if (cv::countNonZero(mask) >= kMinArea) d.node_of.back()[id] = testing::AddSegment(d.map, mask);
    }
    // Intra edges: each node to its 2 nearest neighbours in the frame.
    const auto [first, last] = d.map.FrameNodes(FrameId(static_cast<std::uint32_t>(d.node_of.size() - 1)));
    for (std::uint32_t a = first.value; a < last.value; ++a) {
      std::vector<std::pair<float, std::uint32_t>> near;
      for (std::uint32_t b = first.value; b < last.value; ++b)
        if (b != a) near.push_back({std::hypot(d.map.nodes[a].x - d.map.nodes[b].x, d.map.nodes[a].y - d.map.nodes[b].y), b});
      std::sort(near.begin(), near.end());
      for (std::size_t k = 0; k < std::min<std::size_t>(2, near.size()); ++k) {
        const Edge e = MakeEdge(NodeId(a), NodeId(near[k].second), EdgeType::kIntra);
        if (std::none_of(d.map.edges.begin(), d.map.edges.end(), [&](const Edge& o) {
              return o.source == e.source && o.target == e.target;
            }))
          d.map.edges.push_back(e);
      }
    }
  }
  for (std::size_t t = 0; t + 1 < d.node_of.size(); ++t) {
    for (const auto& [id, n] : d.node_of[t]) for (std::size_t dt = 1; dt <= 2 && t + dt < d.node_of.size(); ++dt) {
      const auto next = d.node_of[t + dt].find(id);
      if (next == d.node_of[t + dt].end()) continue;
      const double a = static_cast<double>(d.map.segments[n.value].area);
      const double b = static_cast<double>(d.map.segments[next->second.value].area);
      d.map.edges.push_back(MakeEdge(n, next->second, EdgeType::kInter,
                                     static_cast<float>(0.4 + 0.6 * std::min(a, b) / std::max(a, b))));
    }
  }
  testing::FinishMap(d.map);
  return d;
}

// How many frames from t on object `id` stays in the map.
int Persistence(const DemoMap& d, std::size_t t, int id) {
  int n = 0;
  while (t + n < d.node_of.size() && d.node_of[t + n].count(id)) ++n;
  return n;
}

// Starts on the largest object of frame 0 that leaves the view, follows an
// object while it stays visible; where it is about to leave, hops to the
// nearest object of the same frame that stays visible for 4 more frames
// (or the one that stays longest).
PlanResult FollowAndHop(const DemoMap& d) {
  PlanResult plan;
  plan.status = PlanResult::Status::kFound;
  const int frames = static_cast<int>(d.node_of.size());
  int id = -1;
  auto area = [&](NodeId n) { return d.map.segments[n.value].area; };
  for (const auto& [candidate, n] : d.node_of[0]) {
    if (Persistence(d, 0, candidate) == frames) continue;
    if (id < 0 || area(n) > area(d.node_of[0].at(id))) id = candidate;
  }
  if (id < 0) id = d.node_of[0].begin()->first;
  for (std::size_t t = 0; t < d.node_of.size(); ++t) {
    if (!d.node_of[t].count(id)) break;
    if (!plan.nodes.empty()) plan.edges.push_back({EdgeType::kInter, 0});
    plan.nodes.push_back(d.node_of[t].at(id));
    const bool last = t + 1 == d.node_of.size();
    if (!last && !d.node_of[t + 1].count(id)) {
      int best = -1;
      const Node& from = d.map.nodes[d.node_of[t].at(id).value];
      auto score = [&](int c) {
        const Node& to = d.map.nodes[d.node_of[t].at(c).value];
        const double dist = std::hypot(to.x - from.x, to.y - from.y);
        return Persistence(d, t, c) >= 5 ? dist : 1e6 - Persistence(d, t, c);
      };
      for (const auto& [candidate, n] : d.node_of[t])
        if (candidate != id && (best < 0 || score(candidate) < score(best))) best = candidate;
      if (best < 0 || Persistence(d, t, best) < 2) break;
      id = best;
      plan.edges.push_back({EdgeType::kIntra, 1});
      plan.nodes.push_back(d.node_of[t].at(id));
      ++plan.cost;
    }
  }
  std::size_t start = 0;
  for (std::size_t i = 1; i <= plan.nodes.size(); ++i) {
    if (i == plan.nodes.size() || plan.edges[i - 1].type == EdgeType::kIntra) {
      plan.tracks.push_back({start, i - 1});
      start = i;
    }
  }
  return plan;
}

TEST(VisualizationDemo, RendersTheFiguresOfTheDemoSequence) {
  simulation::DemoSequenceOptions options;
  if (const char* w = std::getenv("ROBOHOP_VIS_DEMO_WIDTH")) {
    options.width = std::atoi(w);
    options.height = options.width * 3 / 4;
  }
  const auto images = simulation::RenderDemoSequence(options);
  const DemoMap d = BuildDemoMap(simulation::RenderDemoInstanceMasks(options));
  ASSERT_GT(d.map.CountEdges(EdgeType::kInter), 20u);
  const PlanResult plan = FollowAndHop(d);
  ASSERT_GE(plan.cost, 1);
  ASSERT_GE(plan.nodes.size(), 10u);

  const cv::Mat frame = DrawFrame(d.map, FrameId(5), images[5]);
  const cv::Mat matches = DrawMatches(d.map, FrameId(5), images[5], FrameId(7), images[7]);
  EXPECT_GT(d.map.CountEdges(EdgeType::kInter), 0u);
  std::vector<cv::Mat> plan_images;
  for (FrameId f : PlanFrames(d.map, plan)) plan_images.push_back(images[f.value]);
  const cv::Mat figure = DrawPlan(d.map, plan, plan_images);
  EXPECT_EQ(frame.size(), images[5].size());
  EXPECT_EQ(matches.cols, 2 * options.width);
  EXPECT_GT(figure.cols, options.width);

  testing::TempDir tmp;
  std::string dir = tmp.path().string();
  if (const char* env = std::getenv("ROBOHOP_VIS_DEMO_DIR")) dir = env;
  for (const auto& [name, image] : {std::pair{"vis_frame.png", frame}, std::pair{"vis_matches.png", matches},
                                    std::pair{"vis_plan.png", figure}}) {
    const std::string path = dir + "/" + name;
    WriteImage(path, image);
    EXPECT_EQ(cv::imread(path).size(), image.size()) << path;
  }
}

}  // namespace
}  // namespace robohop
