// robohop demo: the built-in end-to-end job, no downloads, no weights.
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/report/report.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw.h"

namespace robohop::cli {
namespace fs = std::filesystem;

namespace {

// The node of `frame` with the highest IoU with one object of `instances`
// (CV_32S ids, 0 = background), preferring the object that covers most of
// the frame, skipping `exclude`. Returns the node and the object id.
std::pair<NodeId, int> BestObjectNode(const TopologicalMap& map, FrameId frame,
                                      const cv::Mat& instances, int exclude) {
  const auto [first, end] = map.FrameNodes(frame);
  std::map<int, int> object_area;
  for (int y = 0; y < instances.rows; ++y)
    for (int x = 0; x < instances.cols; ++x) ++object_area[instances.at<int>(y, x)];
  NodeId best = first;
  int best_object = -1;
  double best_score = -1;
  for (std::uint32_t n = first.value; n < end.value; ++n) {
    const cv::Mat mask = DecodeMask(map.segments[n].mask);
    std::map<int, int> overlap;
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<std::uint8_t>(y, x)) ++overlap[instances.at<int>(y, x)];
    for (const auto& [object, inter] : overlap) {
      if (object <= 0 || object == exclude) continue;
      const int area = object_area[object];
      const double iou = static_cast<double>(inter) /
                         (static_cast<double>(map.segments[n].area) + area - inter);
      const double score = iou * std::sqrt(static_cast<double>(area));
      if (score > best_score) {
        best_score = score;
        best = NodeId(n);
        best_object = object;
      }
    }
  }
  return {best, best_object};
}

}  // namespace

DemoReport RunDemo(const DemoCommand& c) {
  const simulation::DemoSequenceOptions& demo = c.demo;
  RequireValid(demo, "invalid option");
  const fs::path dir(c.output_dir);
  const fs::path image_dir = dir / "images";
  std::error_code ec;
  fs::create_directories(image_dir, ec);
  Require(!ec, c.output_dir + ": cannot create directory: " + ec.message());

  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  std::vector<std::string> paths;
  for (std::size_t i = 0; i < images.size(); ++i) {
    paths.push_back((image_dir / fmt::format("frame_{:03d}.png", i)).string());
    WriteImage(paths.back(), images[i], "demo");
  }
  MapCommand map_cmd;
  map_cmd.inputs = {image_dir.string()};
  map_cmd.output = (dir / "demo.db").string();
  map_cmd.overwrite = fs::exists(map_cmd.output);
  DemoReport out;
  out.images = image_dir.string();
  out.map = RunMap(map_cmd);

  out.plan.map = map_cmd.output;
  out.plan.mode = PlanMode::kIntraDt;
  out.plan.graph = std::make_shared<const TopologicalMap>(LoadMap(map_cmd.output));
  const TopologicalMap& map = *out.plan.graph;
  const Planner planner(map, out.plan.mode);
  // Plan from the segment that best covers the most visible object of the
  // first frame to the one covering the most visible other object of the
  // last frame (the renderer's instance masks say which is which).
  const std::vector<cv::Mat> instances = simulation::RenderDemoInstanceMasks(demo);
  const FrameId last(static_cast<std::uint32_t>(map.NumFrames() - 1));
  const auto [start_node, start_object] = BestObjectNode(map, FrameId(0), instances.front(), -1);
  const auto [goal_node, goal_object] = BestObjectNode(map, last, instances.back(), start_object);
  PlanEndpoints ends;
  ends.from_node = start_node.value;
  ends.to_node = goal_node.value;
  out.plan.plan = PlanBetween(map, planner, ends);
  const PlanResult& plan = out.plan.plan;
  Require(plan.status == PlanResult::Status::kFound, "demo: no plan across the sequence (a bug)");
  std::vector<cv::Mat> plan_images;
  for (FrameId f : PlanFrames(map, plan)) plan_images.push_back(LoadFrameImage(map, f));
  const std::string plan_png = (dir / "plan.png").string();
  WriteImage(plan_png, DrawPlan(map, plan, plan_images));
  const std::string frame_png = (dir / "frame_000_segments.png").string();
  WriteImage(frame_png, DrawFrame(map, FrameId(0), LoadFrameImage(map, FrameId(0))));
  const std::string matches_png = (dir / "matches_000_001.png").string();
  WriteImage(matches_png, DrawMatches(map, FrameId(0), LoadFrameImage(map, FrameId(0)), FrameId(1),
                                    LoadFrameImage(map, FrameId(1))));
  out.start_object = start_object;
  out.goal_object = goal_object;
  out.figures = {plan_png, frame_png, matches_png};
  return out;
}

Json ResultJson(const DemoReport& r) {
  Json out;
  out["images"] = r.images;
  out["map"] = ResultJson(r.map);
  out["plan"] = report::PlanJson(*r.plan.graph, r.plan.plan, r.plan.mode);
  out["start_object"] = r.start_object;
  out["goal_object"] = r.goal_object;
  out["figures"] = r.figures;
  return out;
}

std::string FormatDemo(const DemoReport& r) {
  const std::size_t frames = r.map.summary.frames;
  std::string out = fmt::format("rendered {} synthetic frames into {}\n", frames, r.images);
  out += FormatMap(r.map);
  out += fmt::format("planned from object {} in frame 0 to object {} in frame {}:\n", r.start_object,
                     r.goal_object, frames - 1);
  out += FormatPlan(r.plan);
  out += "figures:\n";
  for (const std::string& f : r.figures) out += "  " + f + "\n";
  return out;
}

}  // namespace robohop::cli
