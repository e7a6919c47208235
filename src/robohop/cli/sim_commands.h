// `robohop sim`: the navigation simulator's commands.
//   sim teach    renders a teach run of a generated world into a data set
//                folder (images, instance masks, categories.json,
//                poses.json) that `robohop map` and `robohop eval
//                association` read
//   sim topdown  draws a generated world from above (optionally with its
//                teach path)
//   sim relight  applies a seeded synthetic illumination change (exposure,
//                gamma, colour cast, noise, blur) to real images
// Typed commands returning typed reports, written as JSON (ResultJson) or
// text (Format*), as in commands.h.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/simulation/illumination.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::cli {

using Json = nlohmann::json;

struct SimTeachCommand {
  simulation::WorldOptions world;    // seed, rooms, min/max objects
  simulation::CameraOptions camera;  // width, height, hfov
  simulation::TeachOptions teach;    // waypoints, step_m
  std::string output;         // data set folder
  bool overwrite = false;     // replace a non-empty output folder's run
  bool progress = true;
};
// What `robohop sim teach` wrote, typed: the world's and camera's options,
// the teach run driven, and what the world holds.
struct SimTeachReport {
  std::string output;                // data set folder
  simulation::WorldOptions world;    // seed, rooms, change, change_seed, ...
  simulation::CameraOptions camera;  // width, height, hfov_deg
  simulation::TeachRun run;          // one pose (image) each, path_m, waypoints
  std::size_t objects = 0;           // the world's objects
  std::size_t categories = 0;        // distinct categories among them
  std::vector<simulation::ObjectChange> changes;  // a changed world's (world.change > 0)
};
// Throws robohop::Error on invalid options or a non-empty output without
// overwrite.
SimTeachReport RunSimTeach(const SimTeachCommand& command);
// {"output", "change", "change_seed", "changes": [{"kind", "instance_id",
// "new_instance_id"?}], "seed", "rooms", "objects", "categories", "images",
// "path_m" (the run's length), "waypoints" (count), "width", "height",
// "hfov_deg"}.
Json ResultJson(const SimTeachReport& report);
std::string FormatSimTeach(const SimTeachReport& report);

struct SimTopDownCommand {
  simulation::WorldOptions world;
  std::string output;          // PNG
  double pixels_per_m = 40;
  bool teach_path = false;     // also draw the teach run's path
  simulation::TeachOptions teach;
  // The drawing's own option, declared (core/fields.h): --pixels-per-m.
  template <class V>
  void Describe(V& v) {
    v(pixels_per_m, {.name = "pixels_per_m", .range = fields::In(1, 400), .unit = "px/m", .doc = "scale"});
  }
};
// What `robohop sim topdown` drew, typed.
struct SimTopDownReport {
  std::string output;      // the PNG
  std::uint32_t seed = 0;  // the world's
  cv::Size size;           // the image's, pixels
  std::size_t objects = 0;
};
SimTopDownReport RunSimTopDown(const SimTopDownCommand& command);
// {"output", "seed", "width", "height", "objects"}.
Json ResultJson(const SimTopDownReport& report);
std::string FormatSimTopDown(const SimTopDownReport& report);

struct SimRelightCommand {
  std::vector<std::string> inputs;  // image files and/or folders
  simulation::IlluminationChange change;
  std::string output;               // folder: <stem>.png per input image
  bool overwrite = false;           // replace images already in the folder
  bool progress = true;
};
// What `robohop sim relight` wrote, typed: each input image and the file
// it was relit into, under the change applied.
struct SimRelightReport {
  std::string output;                   // the folder
  std::vector<std::string> inputs;      // the images read, in order
  std::vector<std::string> written;     // written[i]: inputs[i] relit (<stem>.png)
  simulation::IlluminationChange change;
};
// Throws robohop::Error on invalid options, unreadable images, or an image
// already in the output folder without overwrite.
SimRelightReport RunSimRelight(const SimRelightCommand& command);
// {"output", "images" (count), "change": {"exposure", "gamma", "gain_bgr":
// [b, g, r], "noise_sigma", "blur_sigma_px", "seed"}}.
Json ResultJson(const SimRelightReport& report);
std::string FormatSimRelight(const SimRelightReport& report);

}  // namespace robohop::cli
