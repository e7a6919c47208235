// The robohop command-line tool: one binary, a table of subcommands. Each
// subcommand parses its flags into a typed options struct and calls a typed
// function returning a typed result (an XReport), printed as text (FormatX)
// or, with --json, as ResultJson(report) (the JSON shared with the other
// front ends comes from the report module). Tests call the typed functions
// directly.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/cli/bench_measure.h"
#include "robohop/core/error.h"

#include "robohop/evaluation/association_eval.h"
#include "robohop/evaluation/localization_eval.h"
#include "robohop/export/export.h"
#include "robohop/localization/localizer.h"
#include "robohop/localization/stored_index.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/mapping/shards.h"
#include "robohop/pano/pano.h"
#include "robohop/planning/planner.h"
#include "robohop/report/report.h"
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
  std::string image_list;           // or a file naming the images, one a line (mapping/shards.h ReadImageList)
  // "K/N" or "auto/N": build shard K of N into the folder `output`
  // (mapping/shards.h BuildShardFile); "" builds the whole map.
  std::string shard;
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
// Where a frame of `map --bag` came from: its message in the bag.
struct MapBagFrame {
  std::size_t frame = 0;  // the map frame
  std::size_t index = 0;  // the message's position among the topic's (time order)
  double stamp_s = 0;     // its stamp
};
// What `robohop map` wrote, typed: the summary of the map written, the
// frames this run added, and with --bag the bag, topic and frame sources.
struct MapReport {
  std::string map;  // the map file (with --shard: the shard file)
  report::MapSummary summary;
  std::size_t added_frames = 0;
  // With --shard: the shard's record and whether a finished shard of the
  // same build was found (nothing redone).
  std::optional<ShardRecord> shard;
  bool already_built = false;
  std::string bag, topic;  // "" unless --bag
  int every = 1;
  std::vector<MapBagFrame> bag_frames;
};
MapReport RunMap(const MapCommand& command);
// report::MapSummaryJson's keys (those of `info`), "added_frames", "map",
// and with --bag "bag", "topic", "every", "bag_frames": [{"frame", "index",
// "stamp"}]; with --shard "shard": {"index", "count", "images",
// "first_frame", "frames", "image_list_checksum", "already_built"}.
Json ResultJson(const MapReport& report);

struct InfoCommand {
  std::string map;
};
// Smallest, mean and largest of a per-node or per-frame count.
struct CountStats {
  std::size_t min = 0, max = 0;
  double mean = 0;
};
// What `robohop info` read, typed: the map's summary (with the file's
// schema version) and its degree statistics.
struct InfoReport {
  std::string map;  // the map file
  report::MapSummary summary;
  CountStats nodes_per_frame, intra_degree, inter_degree;
  std::size_t isolated_nodes = 0;             // nodes without any edge
  std::size_t nodes_without_inter_edges = 0;
};
InfoReport RunInfo(const InfoCommand& command);
// report::MapSummaryJson's keys, "map", "nodes_per_frame", "intra_degree",
// "inter_degree" ({"min", "max", "mean"}), "isolated_nodes",
// "nodes_without_inter_edges".
Json ResultJson(const InfoReport& report);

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
// What `robohop localize` found, typed: each image's localization, under
// the localizer options used (the command's, adapted to the map:
// LocalizerOptionsForMap).
struct LocalizeReport {
  std::string map;  // the map file
  std::size_t sessions = 1;  // the map's sessions (the text names an image's session when > 1)
  LocalizerOptions options;
  std::string index = "exact";  // the whole-map retrieval searched (Localizer::IndexMethod)
  bool index_stored = false;    // the map file's stored index (robohop index)
  std::vector<QueryLocalization> images;  // in the order given
};
LocalizeReport RunLocalize(const LocalizeCommand& command);

// robohop index MAP: the map's retrieval index built and stored in it
// (localization/stored_index.h StoreIndex).
struct IndexCommand {
  std::string map;
  std::string rows = "nodes";  // nodes (the Localizer's, at `localizer.layers`) or clip
  localization::IndexOptions index;
  LocalizerOptions localizer;  // layers only
};
localization::StoredIndexReport RunIndex(const IndexCommand& command);
Json ResultJson(const localization::StoredIndexReport& report);
std::string FormatIndex(const localization::StoredIndexReport& report);
// {"map", "layers", "match_threshold", "images": [report::LocalizationJson]}.
Json ResultJson(const LocalizeReport& report);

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
// What `robohop draw` wrote, typed: the figure's kind and PNG, and for a
// plan the plan drawn on the map it was planned on.
struct DrawReport {
  DrawCommand::Kind kind = DrawCommand::Kind::kFrame;
  std::string output;  // the PNG written
  std::string pano;    // draw plan --pano: the panorama given ("" otherwise)
  std::shared_ptr<const TopologicalMap> graph;  // kPlan: the map (the plan's node ids)
  PlanMode mode = PlanMode::kIntraDt;           // kPlan
  PlanResult plan;                              // kPlan
};
DrawReport RunDraw(const DrawCommand& command);
// {"output", "figure": "frame"|"matches"|"plan"|"pano plan", and for a plan
// "plan" (report::PlanJson) and with --pano "pano"}.
Json ResultJson(const DrawReport& report);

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
// What `robohop eval localization` found, typed: the rows of the sweep
// under the options it ran with.
struct EvalLocalizationReport {
  LocalizationEvalOptions options;
  std::size_t map_images = 0, query_images = 0;
  // EvaluateLocalization's: for each setting (options.inter_thresholds, else
  // options.inter), for each entry of options.layers.
  std::vector<LocalizationEvalRow> rows;
  std::string plot;  // the heatmap PNG written ("" none)
};
EvalLocalizationReport RunEvalLocalization(const EvalLocalizationCommand& command);
// {"radius", "map_images", "query_images", "descriptor", "association",
//  "keypoints", "verify_frames", "results": [{"layers", "inter",
//  "inter_threshold", "segment_recall_at_1", "image_recall_at_1",
//  "query_segments", "map_inter_edges", "query_inter_edges",
//  "verified_images"}], "inter_thresholds"? (a sweep), "grid": {"layers",
//  "inter_thresholds", "segment_recall_at_1", "image_recall_at_1"} (rows:
//  layers, columns: settings), "plot"?, "build_options"}.
Json ResultJson(const EvalLocalizationReport& report);

struct DemoCommand {
  std::string output_dir = "robohop_demo";
  simulation::DemoSequenceOptions demo;  // --frames, --width, --height, --objects, --seed (declared)
};
// What `robohop demo` did, typed: the images rendered, the map built from
// them, the plan across it and the figures drawn.
struct DemoReport {
  std::string images;  // the rendered images' folder
  MapReport map;       // the map built from them (RunMap)
  // intra-dt, from the node of start_object in frame 0 to the node of
  // goal_object in the last frame (objects: the renderer's instance ids).
  PlanReport plan;
  int start_object = -1, goal_object = -1;
  std::vector<std::string> figures;  // the plan, frame 0's segments, the matches of frames 0 and 1
};
DemoReport RunDemo(const DemoCommand& command);
// {"images", "map" (the map's ResultJson), "plan" (report::PlanJson),
//  "start_object", "goal_object", "figures": [...]}.
Json ResultJson(const DemoReport& report);

// Text renderings of the results above.
std::string FormatMap(const MapReport& report);
std::string FormatMap(const Json& result);  // a map's ResultJson (a demo's "map")
std::string FormatInfo(const InfoReport& report);
std::string FormatPlan(const Json& result);  // a plan's ResultJson (also a demo's "plan")
std::string FormatPlan(const PlanReport& report);
std::string FormatLocalize(const LocalizeReport& report);
std::string FormatDraw(const DrawReport& report);
std::string FormatEvalLocalization(const EvalLocalizationReport& report);
std::string FormatDemo(const DemoReport& report);

PlanResult PlanBetween(const TopologicalMap& map, const Planner& planner, const PlanEndpoints& ends);

// robohop bench: times each map operation on one thread (build edges,
// aggregate 2 layers, planner build and single-pair plan in intra-dt and
// intra-all, distances to a goal set, retrieval of one frame's segments,
// save and load) on a synthetic map or a map file.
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
// One operation `robohop bench` timed: its timing, the node count its
// per-node figures divide by, and what it computed (the JSON's "result").
struct BenchOperation {
  struct Edges {  // build_edges
    std::size_t intra_edges = 0, inter_edges = 0;
  };
  struct Aggregation {  // aggregate_2_layers: the sum of H^2
    double h2_sum = 0;
  };
  struct Plan {  // plan_<mode>: source to target node
    PlanResult::Status status = PlanResult::Status::kUnreachable;
    int cost = 0;
    std::size_t path_nodes = 0;
  };
  struct Distances {  // distances_to_goal
    std::size_t reached = 0;  // nodes that reach the goal frame
    std::uint64_t sum = 0;    // over them
    int max = 0;
    int source = -1;  // the source node's (-1 unreachable)
  };
  struct Retrieval {  // retrieval: each query segment's best map node
    std::vector<int> hits;
  };
  // std::monostate: nothing computed to report (generate, load_input,
  // planner_build_<mode>, save_map, load_map).
  using Result = std::variant<std::monostate, Edges, Aggregation, Plan, Distances, Retrieval>;

  std::string name;
  internal::Measured time;
  double nodes = 1;  // per-node figures divide by this (at least 1)
  Result result;
};
// What `robohop bench` measured, typed.
struct BenchReport {
  std::string source;                      // "synthetic" or the map file
  std::vector<BenchOperation> operations;  // in the order run
  struct MapSize {
    std::size_t frames = 0, nodes = 0, intra_edges = 0, inter_edges = 0;
    long dim = 0;  // descriptor dimension
    double in_memory_bytes = 0, file_bytes = 0;
  } map;
  std::string map_file;                            // --save-map's file ("" none kept)
  std::optional<bool> rebuilt_edges_match_stored;  // a map file: its edges rebuilt are its own
  struct Inputs {  // the source/target/goal/query conventions
    std::uint32_t source_node = 0, target_node = 0;  // first node of frame 0, last of the last frame
    std::uint32_t goal_frame = 0;                    // the last frame (its nodes the goal set)
    std::size_t goal_nodes = 0;
    std::uint32_t query_frame = 0;                   // the middle frame (its segments the queries)
    long query_nodes = 0;
    GraphOptions graph;  // the edges' options (the map's, else the defaults)
  } inputs;
  double peak_rss_bytes = 0;  // the process's peak over the run
  int threads = 1;

  // The operation called `name`, or null.
  const BenchOperation* Find(const std::string& name) const;
};
BenchReport RunBench(const BenchCommand& command);
// {"source", "operations": [{"name", "seconds", "median_seconds",
//  "first_seconds", "seconds_per_node", "runs", "peak_rss_delta_bytes",
//  "peak_rss_delta_bytes_per_node", "peak_exact", "result"}], "map":
//  {"frames", "nodes", "intra_edges", "inter_edges", "dim",
//  "in_memory_bytes", "in_memory_bytes_per_node", "file_bytes",
//  "file_bytes_per_node"}, "rebuilt_edges_match_stored"?, "map_file"?,
//  "inputs": {...}, "peak_rss_bytes", "peak_rss_bytes_per_node", "threads"}.
Json ResultJson(const BenchReport& report);
std::string FormatBench(const BenchReport& report);

// robohop export: a map file as graphml, edgelist or npz (export/export.h).
struct ExportCommand {
  std::string map;
  std::string output;  // "" = the map's path with the format's extension
  std::string format;  // "graphml" | "edgelist" | "npz"; "" = from the output's extension
};
// What `robohop export` wrote, typed.
struct ExportReport {
  std::string map;     // the map file
  std::string output;  // the file written
  ExportFormat format = ExportFormat::kGraphml;
  std::size_t nodes = 0, edges = 0;  // the map's
  std::uintmax_t bytes = 0;          // the size of the file written
};
ExportReport RunExport(const ExportCommand& command);
// {"map", "output", "format" (its name), "nodes", "edges", "bytes"}.
Json ResultJson(const ExportReport& report);
std::string FormatExport(const ExportReport& report);

// --- Panoramas, localization sweeps, association accuracy. ---

// robohop eval localization --inter-thresholds: "none"/"off" = no inter
// edges, else a theta in [-1, 1]; throws robohop::Error naming the item.
std::vector<std::optional<float>> ParseInterThresholds(const std::vector<std::string>& items);

// robohop pano: an equirectangular panorama cut into frames (pano/pano.h);
// writes output_dir/frame_000.png ... and output_dir/pano.json.
struct PanoCommand {
  std::string panorama;
  std::string output_dir;
  PanoSplitOptions split;
  bool overwrite = false;  // replace the frames of an earlier split
};
// What `robohop pano` wrote, typed: the split (the panorama's size, each
// view and its file) under the options it was cut with.
struct PanoReport {
  std::string panorama;    // as given
  std::string output_dir;  // the frames' folder
  std::string json;        // output_dir/pano.json
  PanoSplitOptions options;
  PanoSplit split;  // views[i] is written to output_dir/files[i]
};
PanoReport RunPano(const PanoCommand& command);
// {"panorama", "output", "json", "fov_deg", "pitch_deg", "width", "height",
//  "pano_width", "pano_height", "frames": [{"path", "yaw_deg"}]}.
Json ResultJson(const PanoReport& report);
std::string FormatPano(const PanoReport& report);

// The figure of `draw plan --pano`: `pano` as in DrawCommand::pano; the
// map's frame f is the split's view f. Throws robohop::Error naming the
// file when the split or the panorama cannot be read or does not match.
cv::Mat DrawPanoPlanFigure(const TopologicalMap& map, const PlanResult& plan, PlanMode mode,
                           const std::string& pano, double pano_fov);

// robohop eval association DIR (evaluation/association_eval.h).
struct EvalAssociationCommand {
  std::string dataset;
  AssociationEvalOptions eval;
  std::vector<std::string> compare_npy;  // extra npy descriptor folders
  bool matches = false;                  // also list every segment's match
  int threads = 0;
  bool progress = true;
};
// What `robohop eval association` found, typed: the evaluation's result on
// the data set and the options it ran under (the --compare-npy folders are
// options.extra_describers).
struct EvalAssociationReport {
  std::string dataset;
  AssociationEvalOptions options;
  AssociationEvalResult result;  // result.descriptors: the build's describer first
  bool matches = false;          // list every segment's match in the JSON
};
EvalAssociationReport RunEvalAssociation(const EvalAssociationCommand& command);
// {"dataset", "images", "segments", "segments_total", "segments_small",
//  "segments_unassigned", "segments_matchable", "instances", "categories",
//  "min_iou", "min_area_fraction", "results": [{"descriptor",
//  "instance_accuracy", "category_accuracy", "segments", "matches"?}],
//  "descriptor", "instance_accuracy", "category_accuracy" (the first row's),
//  "build_options", "inter_edges": {"association", "total", "judged",
//  "correct", "precision", "correct_per_segment"}}.
Json ResultJson(const EvalAssociationReport& report);
std::string FormatEvalAssociation(const EvalAssociationReport& report);

}  // namespace robohop::cli
