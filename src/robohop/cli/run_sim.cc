// robohop sim teach | topdown | relight.
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "robohop/cli/run_folder.h"
#include "robohop/cli/sim_commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/progress.h"

namespace robohop::cli {
namespace fs = std::filesystem;

namespace {

void Validate(const SimTeachCommand& c) {
  RequireValid(c.world, "sim teach");
  RequireValid(c.camera, "sim teach");
  RequireValid(c.teach, "sim teach");
  Require(!c.output.empty(), "-o/--output: an output folder is required");
}

// Refuses a non-empty folder unless overwrite; with overwrite removes only
// what a teach run writes (PrepareRunFolder, as `navigate --record`).
void PrepareOutput(const SimTeachCommand& c) {
  PrepareRunFolder(c.output, "-o/--output", c.overwrite, "teach run", [](const fs::path& p) {
    const std::string name = p.filename().string();
    return name == "images" || name == "instances" || name == "categories.json" || name == "poses.json";
  });
}

}  // namespace

SimTeachReport RunSimTeach(const SimTeachCommand& c) {
  Validate(c);
  PrepareOutput(c);
  const simulation::World world = simulation::World::Generate(c.world);
  SimTeachReport out;
  out.output = c.output;
  out.world = c.world;
  out.camera = c.camera;
  out.run = simulation::PlanTeachRun(world, c.teach);
  ProgressBar bar("rendering", out.run.poses.size(), c.progress ? -1 : 0);
  simulation::WriteTeachRun(world, out.run, c.camera, c.output, bar.Callback());
  bar.Finish();
  std::set<std::string> categories;
  for (const simulation::SimObject& o : world.objects()) categories.insert(o.category);
  out.objects = world.objects().size();
  out.categories = categories.size();
  out.changes = world.changes();
  return out;
}

Json ResultJson(const SimTeachReport& r) {
  Json changes = Json::array();
  for (const simulation::ObjectChange& ch : r.changes) {
    Json j = {{"kind", simulation::ObjectChangeName(ch.kind)}, {"instance_id", ch.instance_id}};
    if (ch.new_instance_id) j["new_instance_id"] = ch.new_instance_id;
    changes.push_back(std::move(j));
  }
  return {{"output", r.output},
          {"change", r.world.change},
          {"change_seed", r.world.change_seed},
          {"changes", changes},
          {"seed", r.world.seed},
          {"rooms", r.world.rooms},
          {"objects", r.objects},
          {"categories", r.categories},
          {"images", r.run.poses.size()},
          {"path_m", r.run.path_m.back()},
          {"waypoints", r.run.waypoints.size()},
          {"width", r.camera.width},
          {"height", r.camera.height},
          {"hfov_deg", r.camera.hfov_deg}};
}

std::string FormatSimTeach(const SimTeachReport& r) {
  std::string changed;
  if (!r.changes.empty()) {
    std::map<simulation::ObjectChange::Kind, int> kinds;
    for (const simulation::ObjectChange& ch : r.changes) ++kinds[ch.kind];
    changed = fmt::format(", after {} objects changed ({} moved, {} removed, {} replaced)", r.changes.size(),
                          kinds[simulation::ObjectChange::Kind::kMoved],
                          kinds[simulation::ObjectChange::Kind::kRemoved],
                          kinds[simulation::ObjectChange::Kind::kReplaced]);
  }
  return fmt::format(
      "teach run of world seed {} ({} rooms, {} objects of {} categories{}): {} images at {}x{} "
      "(hfov {} deg) along {:.1f} m through {} waypoints, written to {}\n",
      r.world.seed, r.world.rooms, r.objects, r.categories, changed, r.run.poses.size(), r.camera.width,
      r.camera.height, r.camera.hfov_deg, r.run.path_m.back(), r.run.waypoints.size(), r.output);
}

SimTopDownReport RunSimTopDown(const SimTopDownCommand& c) {
  RequireValid(c.world, "sim topdown");
  Require(!c.output.empty(), "-o/--output: a PNG path is required");
  const simulation::World world = simulation::World::Generate(c.world);
  std::vector<std::vector<simulation::Pose2D>> paths;
  if (c.teach_path) {
    RequireValid(c.teach, "sim topdown");
    paths.push_back(simulation::PlanTeachRun(world, c.teach).poses);
  }
  const cv::Mat image = simulation::DrawTopDown(world, paths, c.pixels_per_m);
  WriteImage(c.output, image, "--output");
  return {c.output, c.world.seed, image.size(), world.objects().size()};
}

Json ResultJson(const SimTopDownReport& r) {
  return {{"output", r.output}, {"seed", r.seed}, {"width", r.size.width},
          {"height", r.size.height}, {"objects", r.objects}};
}

std::string FormatSimTopDown(const SimTopDownReport& r) {
  return fmt::format("top view of world seed {} ({} objects), {}x{} pixels, written to {}\n", r.seed, r.objects,
                     r.size.width, r.size.height, r.output);
}

SimRelightReport RunSimRelight(const SimRelightCommand& c) {
  RequireValid(c.change, "sim relight");
  Require(!c.output.empty(), "-o/--output: a folder is required");
  SimRelightReport out;
  out.output = c.output;
  out.change = c.change;
  out.inputs = ListImages(c.inputs);
  std::filesystem::create_directories(c.output);
  for (const std::string& in : out.inputs) {
    const std::string written =
        (std::filesystem::path(c.output) / std::filesystem::path(in).stem()).string() + ".png";
    Require(c.overwrite || !std::filesystem::exists(written), written + ": exists (pass --overwrite to replace it)");
    out.written.push_back(written);
  }
  ProgressBar bar("relighting", out.inputs.size(), c.progress ? -1 : 0);
  for (std::size_t i = 0; i < out.inputs.size(); ++i) {
    WriteImage(out.written[i],
               simulation::ApplyIllumination(ReadImage(out.inputs[i]), c.change, static_cast<std::uint32_t>(i)),
               "--output");
    bar.Update(i + 1);
  }
  bar.Finish();
  return out;
}

Json ResultJson(const SimRelightReport& r) {
  const simulation::IlluminationChange& x = r.change;
  return {{"output", r.output},
          {"images", r.inputs.size()},
          {"change",
           {{"exposure", x.exposure}, {"gamma", x.gamma}, {"gain_bgr", {x.gain_b, x.gain_g, x.gain_r}},
            {"noise_sigma", x.noise_sigma}, {"blur_sigma_px", x.blur_sigma_px}, {"seed", x.seed}}}};
}

std::string FormatSimRelight(const SimRelightReport& r) {
  return fmt::format("{} images relit into {}\n", r.inputs.size(), r.output);
}

}  // namespace robohop::cli
