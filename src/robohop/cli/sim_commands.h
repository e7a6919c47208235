// `robohop sim`: the navigation simulator's commands.
//   sim teach    renders a teach run of a generated world into a data set
//                folder (images, instance masks, categories.json,
//                poses.json) that `robohop map` and `robohop eval
//                association` read
//   sim topdown  draws a generated world from above (optionally with its
//                teach path)
//   sim relight  applies a seeded synthetic illumination change (exposure,
//                gamma, colour cast, noise, blur) to real images
// Typed commands returning JSON, as in commands.h.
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
// Returns {"output", "seed", "rooms", "objects", "categories", "images",
// "path_m", "waypoints", "width", "height", "hfov_deg"}. Throws
// robohop::Error on invalid options or a non-empty output without overwrite.
Json RunSimTeach(const SimTeachCommand& command);
std::string FormatSimTeach(const Json& result);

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
// Returns {"output", "seed", "width", "height", "objects"}.
Json RunSimTopDown(const SimTopDownCommand& command);
std::string FormatSimTopDown(const Json& result);

struct SimRelightCommand {
  std::vector<std::string> inputs;  // image files and/or folders
  simulation::IlluminationChange change;
  std::string output;               // folder: <stem>.png per input image
  bool overwrite = false;           // replace images already in the folder
  bool progress = true;
};
// Returns {"output", "images", "change": {...}}. Throws robohop::Error on
// invalid options, unreadable images, or an image already in the output
// folder without overwrite.
Json RunSimRelight(const SimRelightCommand& command);
std::string FormatSimRelight(const Json& result);

}  // namespace robohop::cli
