// robohop demo: the built-in end-to-end job, no downloads, no weights.
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw.h"

namespace robohop::cli {
namespace fs = std::filesystem;

Json RunDemo(const DemoCommand& c) {
  DemoSequenceOptions demo;
  demo.frames = c.frames;
  demo.seed = c.seed;
  std::string error;
  Require(demo.IsValid(&error), "invalid option: " + error);
  const fs::path dir(c.output_dir);
  const fs::path image_dir = dir / "images";
  std::error_code ec;
  fs::create_directories(image_dir, ec);
  Require(!ec, c.output_dir + ": cannot create directory: " + ec.message());

  const std::vector<cv::Mat> images = RenderDemoSequence(demo);
  std::vector<std::string> paths;
  for (std::size_t i = 0; i < images.size(); ++i) {
    paths.push_back((image_dir / fmt::format("frame_{:03d}.png", i)).string());
    Require(cv::imwrite(paths.back(), images[i]), paths.back() + ": cannot write image");
  }
  MapCommand map_cmd;
  map_cmd.inputs = {image_dir.string()};
  map_cmd.output = (dir / "demo.db").string();
  map_cmd.overwrite = fs::exists(map_cmd.output);
  Json mapped = RunMap(map_cmd);

  const TopologicalMap map = LoadMap(map_cmd.output);
  const Planner planner(map, PlanMode::kIntraDt);
  PlanEndpoints ends;
  ends.from_frame = 0;
  ends.to_frame = static_cast<std::uint32_t>(map.NumFrames() - 1);
  const PlanResult plan = PlanBetween(map, planner, ends);
  Require(plan.status == PlanResult::Status::kFound, "demo: no plan across the sequence (a bug)");
  std::vector<cv::Mat> plan_images;
  for (FrameId f : PlanFrames(map, plan)) plan_images.push_back(LoadFrameImage(map, f));
  const std::string plan_png = (dir / "plan.png").string();
  WritePng(plan_png, DrawPlan(map, plan, plan_images));
  const std::string frame_png = (dir / "frame_000_segments.png").string();
  WritePng(frame_png, DrawFrame(map, FrameId(0), LoadFrameImage(map, FrameId(0))));
  const std::string matches_png = (dir / "matches_000_001.png").string();
  WritePng(matches_png, DrawMatches(map, FrameId(0), LoadFrameImage(map, FrameId(0)), FrameId(1),
                                    LoadFrameImage(map, FrameId(1))));
  Json out;
  out["images"] = image_dir.string();
  out["map"] = mapped;
  out["plan"] = PlanToJson(map, plan, PlanMode::kIntraDt);
  out["figures"] = {plan_png, frame_png, matches_png};
  return out;
}

std::string FormatDemo(const Json& r) {
  std::string out = fmt::format("rendered {} synthetic frames into {}\n", r["map"]["frames"].get<std::size_t>(),
                                r["images"].get<std::string>());
  out += FormatMap(r["map"]);
  out += fmt::format("planned from frame 0 to frame {}:\n", r["map"]["frames"].get<std::size_t>() - 1);
  out += FormatPlan(r["plan"]);
  out += "figures:\n";
  for (const auto& f : r["figures"]) out += "  " + f.get<std::string>() + "\n";
  return out;
}

}  // namespace robohop::cli
