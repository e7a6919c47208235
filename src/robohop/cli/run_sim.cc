// robohop sim teach | topdown.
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

Json RunSimTeach(const SimTeachCommand& c) {
  Validate(c);
  PrepareOutput(c);
  const simulation::World world = simulation::World::Generate(c.world);
  const simulation::TeachRun run = simulation::PlanTeachRun(world, c.teach);
  ProgressBar bar("rendering", run.poses.size(), c.progress ? -1 : 0);
  simulation::WriteTeachRun(world, run, c.camera, c.output, bar.Callback());
  bar.Finish();
  std::set<std::string> categories;
  for (const simulation::SimObject& o : world.objects()) categories.insert(o.category);
  Json changes = Json::array();
  for (const simulation::ObjectChange& ch : world.changes()) {
    Json j = {{"kind", simulation::ObjectChangeName(ch.kind)}, {"instance_id", ch.instance_id}};
    if (ch.new_instance_id) j["new_instance_id"] = ch.new_instance_id;
    changes.push_back(std::move(j));
  }
  return {{"output", c.output},
          {"change", c.world.change},
          {"change_seed", c.world.change_seed},
          {"changes", changes},
          {"seed", c.world.seed},
          {"rooms", c.world.rooms},
          {"objects", world.objects().size()},
          {"categories", categories.size()},
          {"images", run.poses.size()},
          {"path_m", run.path_m.back()},
          {"waypoints", run.waypoints.size()},
          {"width", c.camera.width},
          {"height", c.camera.height},
          {"hfov_deg", c.camera.hfov_deg}};
}

std::string FormatSimTeach(const Json& r) {
  std::string changed;
  if (!r["changes"].empty()) {
    std::map<std::string, int> kinds;
    for (const Json& ch : r["changes"]) ++kinds[ch["kind"].get<std::string>()];
    changed = fmt::format(", after {} objects changed ({} moved, {} removed, {} replaced)", r["changes"].size(),
                          kinds["moved"], kinds["removed"], kinds["replaced"]);
  }
  return fmt::format(
      "teach run of world seed {} ({} rooms, {} objects of {} categories{}): {} images at {}x{} "
      "(hfov {} deg) along {:.1f} m through {} waypoints, written to {}\n",
      r["seed"].get<std::uint32_t>(), r["rooms"].get<int>(), r["objects"].get<std::size_t>(),
      r["categories"].get<std::size_t>(), changed, r["images"].get<std::size_t>(), r["width"].get<int>(),
      r["height"].get<int>(), r["hfov_deg"].get<double>(), r["path_m"].get<double>(),
      r["waypoints"].get<std::size_t>(), r["output"].get<std::string>());
}

Json RunSimTopDown(const SimTopDownCommand& c) {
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
  return {{"output", c.output}, {"seed", c.world.seed}, {"width", image.cols},
          {"height", image.rows}, {"objects", world.objects().size()}};
}

std::string FormatSimTopDown(const Json& r) {
  return fmt::format("top view of world seed {} ({} objects), {}x{} pixels, written to {}\n",
                     r["seed"].get<std::uint32_t>(), r["objects"].get<std::size_t>(),
                     r["width"].get<int>(), r["height"].get<int>(), r["output"].get<std::string>());
}

Json RunSimRelight(const SimRelightCommand& c) {
  RequireValid(c.change, "sim relight");
  Require(!c.output.empty(), "-o/--output: a folder is required");
  const std::vector<std::string> images = ListImages(c.inputs);
  std::filesystem::create_directories(c.output);
  std::vector<std::string> outputs;
  for (const std::string& in : images) {
    const std::string out = (std::filesystem::path(c.output) / std::filesystem::path(in).stem()).string() + ".png";
    Require(c.overwrite || !std::filesystem::exists(out), out + ": exists (pass --overwrite to replace it)");
    outputs.push_back(out);
  }
  ProgressBar bar("relighting", images.size(), c.progress ? -1 : 0);
  for (std::size_t i = 0; i < images.size(); ++i) {
    WriteImage(outputs[i], simulation::ApplyIllumination(ReadImage(images[i]), c.change, static_cast<std::uint32_t>(i)),
               "--output");
    bar.Update(i + 1);
  }
  bar.Finish();
  const simulation::IlluminationChange& x = c.change;
  return {{"output", c.output},
          {"images", images.size()},
          {"change",
           {{"exposure", x.exposure}, {"gamma", x.gamma}, {"gain_bgr", {x.gain_b, x.gain_g, x.gain_r}},
            {"noise_sigma", x.noise_sigma}, {"blur_sigma_px", x.blur_sigma_px}, {"seed", x.seed}}}};
}

std::string FormatSimRelight(const Json& r) {
  return fmt::format("{} images relit into {}\n", r["images"].get<std::size_t>(), r["output"].get<std::string>());
}

}  // namespace robohop::cli
