// The robohop command-line tool: one binary, a table of subcommands. Each
// subcommand parses its flags into a typed options struct and calls a typed
// function returning a JSON result, printed as text or (--json) as JSON.
// Tests call the typed functions directly.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/core/error.h"

#include "robohop/evaluation/association_eval.h"
#include "robohop/evaluation/localization_eval.h"
#include "robohop/localization/localizer.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/pano/pano.h"
#include "robohop/planning/planner.h"
#include "robohop/simulation/demo_sequence.h"

namespace robohop::cli {

using Json = nlohmann::json;

// A usage error found after parsing (flags that exclude each other, a
// required choice missing): the CLI prints it and exits 2, as for a parse
// error; bad input stays robohop::Error (exit 1).
struct UsageError : Error {
  using Error::Error;
};
inline void RequireUsage(bool ok, const std::string& message) {
  if (!ok) throw UsageError(message);
}

// JSON text of a result; strings that are not UTF-8 (file names are bytes)
// have their bad bytes replaced by U+FFFD instead of failing after the work
// is done. indent < 0: one line.
inline std::string DumpJson(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

struct MapCommand {
  std::vector<std::string> inputs;  // image files and/or folders
  std::string bag, topic;           // or a ROS 1 bag's image topic (core/bag.h)
  int every = 1;                    // with bag: every N-th image from the first
  std::string output;               // map file
  bool append = false;              // add frames to an existing map
  bool overwrite = false;           // replace an existing map
  MapBuildOptions build;
  // Build options the user gave, as typed ("--width 64"): --append refuses
  // them when they differ from the options the map was built with.
  std::vector<std::string> build_flags_given;
  int threads = 0;                  // 0: all hardware threads
  bool progress = true;
  // The command's own option, declared (core/fields.h): --every.
  template <class V>
  void Describe(V& v) {
    v(every, {.name = "every", .range = fields::In(1, 1000000), .doc = "with --bag: every N-th image from the first"});
  }
};
Json RunMap(const MapCommand& command);

struct InfoCommand {
  std::string map;
};
Json RunInfo(const InfoCommand& command);

// Endpoints of a plan: node ids, frames (any node of the frame), or texts
// (the node whose CLIP vector best matches it; needs a map with CLIP vectors,
// clip_model defaults to the map's).
struct PlanEndpoints {
  std::optional<std::uint32_t> from_node, to_node, from_frame, to_frame;
  std::string from_text, to_text;
  std::string clip_model;
  Device device = Device::kCpu;
};

struct PlanCommand {
  std::string map;
  PlanEndpoints endpoints;
  PlanMode mode = PlanMode::kIntraDt;
  std::string draw_path;  // optional PNG of the plan
};
// What `robohop plan` found, typed: the plan (its status gives the exit
// code: 0 found, 3 unreachable) on the map it was planned on.
struct PlanReport {
  std::string map;  // the map file
  PlanMode mode = PlanMode::kIntraDt;
  std::shared_ptr<const TopologicalMap> graph;  // the map as loaded (the plan's node ids)
  PlanResult plan;
  Json text_matches;   // null unless an endpoint was a text ({"from"?, "to"?})
  std::string figure;  // the PNG drawn ("" none)
};
PlanReport RunPlan(const PlanCommand& command);
// {"status": "found"|"unreachable", "mode", "cost", "hops", "nodes", "edges",
// "tracks" (report::PlanJson), "map", "text_matches"?, "figure"?}.
Json ResultJson(const PlanReport& report);

struct LocalizeCommand {
  std::string map;
  std::vector<std::string> images;
  LocalizerOptions localizer;
  // --threshold; unset: the map's descriptor's default
  // (DefaultMatchThreshold: 0.97 for classical-v1).
  std::optional<float> threshold;
  bool resize = false;  // resize images of another size to the map's
  int threads = 0;
  bool progress = true;
};
Json RunLocalize(const LocalizeCommand& command);

struct DrawCommand {
  enum class Kind { kFrame, kMatches, kPlan } kind = Kind::kFrame;
  std::string map;
  std::string output;
  std::uint32_t frame_a = 0, frame_b = 1;
  PlanEndpoints endpoints;
  PlanMode mode = PlanMode::kIntraDt;
  // draw plan: wrap the plan around a panorama (DrawPanoPlanFigure): a
  // pano.json written by `robohop pano`, its folder, or the panorama image
  // itself (then frames are views at yaw 360 i / frames, `pano_fov` wide).
  std::string pano;
  double pano_fov = 90;  // degrees, only with a panorama image
};
Json RunDraw(const DrawCommand& command);

struct EvalLocalizationCommand {
  std::vector<std::string> map_images;
  std::vector<std::string> query_images;
  LocalizationEvalOptions eval;
  int threads = 0;
  bool progress = true;
  std::string plot;                    // heatmap PNG of the grid ("" = none)
  std::string plot_metric = "segment";  // "segment" or "image" Recall@1
  // The command's own options, declared (core/fields.h): --plot, --plot-metric.
  template <class V>
  void Describe(V& v) {
    v(plot, {.name = "plot", .doc = "write the grid as a heatmap PNG (layers x thresholds)"});
    v(plot_metric, {.name = "plot_metric", .doc = "heatmap of segment or image Recall@1", .choices = "segment|image"});
  }
};
Json RunEvalLocalization(const EvalLocalizationCommand& command);

struct DemoCommand {
  std::string output_dir = "robohop_demo";
  simulation::DemoSequenceOptions demo;  // --frames, --width, --height, --objects, --seed (declared)
};
Json RunDemo(const DemoCommand& command);

// Text renderings of the results above.
std::string FormatMap(const Json& result);
std::string FormatInfo(const Json& result);
std::string FormatPlan(const Json& result);  // a plan's ResultJson (also a demo's "plan")
std::string FormatPlan(const PlanReport& report);
std::string FormatLocalize(const Json& result);
std::string FormatDraw(const Json& result);
std::string FormatEvalLocalization(const Json& result);
std::string FormatDemo(const Json& result);

PlanResult PlanBetween(const TopologicalMap& map, const Planner& planner, const PlanEndpoints& ends);

// robohop bench: times each map operation on one thread (build edges,
// aggregate 2 layers, planner build and single-pair plan in intra-dt and
// intra-all, distances to a goal set, retrieval of one frame's segments,
// save and load) on a synthetic map or a map file. Returns "operations"
// (seconds, per node, peak RSS delta), "map" (sizes, file and memory bytes
// per node) and "inputs" (the source/target/goal/query conventions).
struct BenchCommand {
  std::string map;                    // a map file; empty: a synthetic map
  std::uint64_t synthetic_nodes = 0;  // synthetic map size in nodes (rounded up to whole frames)
  int nodes_per_frame = 50;           // synthetic: segments per frame, >= 1
  int dim = 384;                      // synthetic: descriptor dimension, >= 1
  std::uint32_t seed = 1;             // synthetic: random seed
  bool masks = true;                  // synthetic: 36x24 px ellipse masks (realistic file size)
  std::string save_map;               // keep the saved map file here ("" = temp file, removed)
  double min_seconds = 0.5;           // repeat fast operations until this long; median reported
  // The numbers, declared (core/fields.h): --synthetic-nodes,
  // --nodes-per-frame, --dim, --seed, --min-seconds.
  template <class V>
  void Describe(V& v) {
    using fields::In;
    v(synthetic_nodes, {.name = "synthetic_nodes", .range = In(2, 1e8), .unit = "nodes",
                        .doc = "synthetic map size (rounded up to whole frames); or --map"});
    v(nodes_per_frame, {.name = "nodes_per_frame", .range = In(1, 100000), .doc = "synthetic: segments per frame"});
    v(dim, {.name = "dim", .range = In(1, 65536), .doc = "synthetic: descriptor dimension"});
    v(seed, {.name = "seed", .doc = "synthetic: random seed"});
    v(min_seconds, {.name = "min_seconds", .range = In(0, 600), .unit = "s", .doc = "repeat fast operations until this long"});
  }
};
Json RunBench(const BenchCommand& command);
std::string FormatBench(const Json& result);

// robohop export: a map file as graphml, edgelist or npz (export/export.h).
struct ExportCommand {
  std::string map;
  std::string output;  // "" = the map's path with the format's extension
  std::string format;  // "graphml" | "edgelist" | "npz"; "" = from the output's extension
};
Json RunExport(const ExportCommand& command);
std::string FormatExport(const Json& result);

// --- Panoramas, localization sweeps, association accuracy. ---

// robohop eval localization --inter-thresholds: "none"/"off" = no inter
// edges, else a theta in [-1, 1]; throws robohop::Error naming the item.
std::vector<std::optional<float>> ParseInterThresholds(const std::vector<std::string>& items);

// robohop pano: an equirectangular panorama cut into frames (pano/pano.h);
// writes output_dir/frame_000.png ... and output_dir/pano.json. Returns
// {"panorama", "output", "json", "fov_deg", "width", "height",
//  "frames": [{"path", "yaw_deg"}]}.
struct PanoCommand {
  std::string panorama;
  std::string output_dir;
  PanoSplitOptions split;
  bool overwrite = false;  // replace the frames of an earlier split
};
Json RunPano(const PanoCommand& command);
std::string FormatPano(const Json& result);

// The figure of `draw plan --pano`: `pano` as in DrawCommand::pano; the
// map's frame f is the split's view f. Throws robohop::Error naming the
// file when the split or the panorama cannot be read or does not match.
cv::Mat DrawPanoPlanFigure(const TopologicalMap& map, const PlanResult& plan, PlanMode mode,
                           const std::string& pano, double pano_fov);

// robohop eval association DIR (evaluation/association_eval.h). Returns
// {"instance_accuracy", "category_accuracy", "segments", "descriptor", ...,
//  "results": [{"descriptor", "instance_accuracy", "category_accuracy"}]}
// with the first descriptor (the build's) at the top level.
struct EvalAssociationCommand {
  std::string dataset;
  AssociationEvalOptions eval;
  std::vector<std::string> compare_npy;  // extra npy descriptor folders
  bool matches = false;                  // also list every segment's match
  int threads = 0;
  bool progress = true;
};
Json RunEvalAssociation(const EvalAssociationCommand& command);
std::string FormatEvalAssociation(const Json& result);

}  // namespace robohop::cli
