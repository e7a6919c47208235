// The core subcommands: mapping, planning, localization, drawing, export,
// benchmarks, panoramas and the map-quality evaluations (see subcommand.h).
#include <iostream>

#include "robohop/cli/flags.h"
#include "robohop/cli/subcommand.h"
#include "robohop/core/error.h"

namespace robohop::cli {

int Emit(const Json& result, bool json, std::string (*format)(const Json&)) {
  if (json) std::cout << DumpJson(result, 2) << "\n";
  else std::cout << format(result);
  return 0;
}

int EmitText(const std::string& text) {
  std::cout << text;
  return 0;
}

std::vector<Subcommand> CoreSubcommands() {
  return {
      {"demo", "Render a synthetic sequence, map it, plan across it and draw the plan (no downloads)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<DemoCommand>();
         app.add_option("-o,--output", c->output_dir, "Output folder")->capture_default_str();
         // DemoSequenceOptions as declared: --frames, --seed (today's),
         // --width, --height, --objects; ranges checked at parse, naming the
         // flag, frames * width * height <= 1e9 when it runs.
         AddDeclaredFlags(app, c->demo);
         return [c, &json] { return Emit(RunDemo(*c), json, FormatDemo); };
       }},
      {"map", "Build a map file from images (folders or files, in order) or a ROS bag's image topic",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<MapCommand>();
         app.add_option("inputs", c->inputs, "Image files or folders");
         app.add_option("--bag", c->bag, "A ROS 1 bag: map the images of --topic (a recorded drive)");
         app.add_option("--topic", c->topic, "Image topic of --bag (sensor_msgs/Image or CompressedImage)");
         app.add_option("--every", c->every, "With --bag: every N-th image from the first")
             ->check(CLI::Range(1, 1000000))->capture_default_str();
         app.add_option("-o,--output", c->output, "Map file to write")->required();
         app.add_flag("--append", c->append, "Add the images as new frames of an existing map");
         app.add_flag("--overwrite", c->overwrite, "Replace an existing map file");
         const std::vector<CLI::Option*> build_flags = AddBuildFlags(app, c->build);
         AddThreadsFlag(app, c->threads);
         return [c, &json, build_flags] {
           c->progress = !json;
           c->build_flags_given = GivenOptions(build_flags);
           return Emit(RunMap(*c), json, FormatMap);
         };
       }},
      {"info", "Print a map's counts, options and degree statistics",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<InfoCommand>();
         app.add_option("map", c->map, "Map file")->required();
         return [c, &json] { return Emit(RunInfo(*c), json, FormatInfo); };
       }},
      {"plan", "Plan a segment-level path (inter-image edges cost 0, intra-image hops 1)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<PlanCommand>();
         app.add_option("map", c->map, "Map file")->required();
         AddEndpointFlags(app, c->endpoints);
         AddModeFlag(app, c->mode);
         app.add_option("--draw", c->draw_path, "Also draw the plan to this PNG");
         return [c, &json] {
           const PlanReport r = RunPlan(*c);
           Emit(r, json, FormatPlan);
           return r.plan.status == PlanResult::Status::kFound ? 0 : 3;
         };
       }},
      {"localize", "Localize images in a map by segment retrieval and frame voting",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<LocalizeCommand>();
         app.add_option("map", c->map, "Map file")->required();
         app.add_option("images", c->images, "Query image files or folders")->required();
         // LocalizerOptions as declared: --layers, --match-threshold (alias
         // --threshold), --query-sequence (the switch --sequence),
         // --verify-frames; the rules needing the map (verify_frames needs
         // keypoints) when it runs, naming these flags.
         AddDeclaredFlags(app, c->localizer, {.switches = {"query_sequence"}, .name_fields = true});
         app.add_flag("--resize", c->resize, "Resize images of another size to the map's frame size");
         // The threshold given, else the map's descriptor's (LocalizerOptionsForMap).
         const CLI::Option* derived = app.get_option("--match-threshold");
         const CLI::Option* alias = app.get_option("--threshold");
         app.parse_complete_callback([c, derived, alias] {
           if (derived->count() > 0 || alias->count() > 0) c->threshold = c->localizer.match_threshold;
         });
         AddThreadsFlag(app, c->threads);
         return [c, &json] {
           c->progress = !json;
           return Emit(RunLocalize(*c), json, FormatLocalize);
         };
       }},
      {"draw", "Draw a frame's segments and edges, inter-image matches, or a plan to PNG",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<DrawCommand>();
         app.require_subcommand(1);
         auto* frame = app.add_subcommand("frame", "A frame with its segments, centroids and intra edges");
         frame->add_option("map", c->map, "Map file")->required();
         frame->add_option("frame", c->frame_a, "Frame index")->required();
         frame->add_option("-o,--output", c->output, "PNG to write")->required();
         frame->callback([c] { c->kind = DrawCommand::Kind::kFrame; });
         auto* matches = app.add_subcommand("matches", "Inter-image matches between two frames");
         matches->add_option("map", c->map, "Map file")->required();
         matches->add_option("frame_a", c->frame_a, "First frame")->required();
         matches->add_option("frame_b", c->frame_b, "Second frame")->required();
         matches->add_option("-o,--output", c->output, "PNG to write")->required();
         matches->callback([c] { c->kind = DrawCommand::Kind::kMatches; });
         auto* plan = app.add_subcommand("plan", "A plan: the frames it crosses, its segments and hops");
         plan->add_option("map", c->map, "Map file")->required();
         AddEndpointFlags(*plan, c->endpoints);
         AddModeFlag(*plan, c->mode);
         plan->add_option("-o,--output", c->output, "PNG to write")->required();
         plan->add_option("--pano", c->pano,
                          "Draw the plan wrapped around the panorama the frames were cut from: "
                          "DIR/pano.json of `robohop pano` (or DIR), or the panorama image");
         plan->add_option("--pano-fov", c->pano_fov, "With a panorama image: the frames' field of view (deg)")
             ->check(CLI::Range(1.0, 170.0))->capture_default_str();
         plan->callback([c] { c->kind = DrawCommand::Kind::kPlan; });
         return [c, &json] { return Emit(RunDraw(*c), json, FormatDraw); };
       }},
      {"export", "Export a map as GraphML, an edge list or NumPy .npz (networkx, Gephi, numpy)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<ExportCommand>();
         app.add_option("map", c->map, "Map file")->required();
         app.add_option("-o,--output", c->output, "File to write (default: the map's path with the format's extension)");
         app.add_option("--format", c->format, "graphml, edgelist or npz (default: from the output's extension)")
             ->check(CLI::IsMember({"graphml", "edgelist", "npz"}));
         return [c, &json] { return Emit(RunExport(*c), json, FormatExport); };
       }},
      {"bench", "Time each map operation (one thread) on a synthetic map of N nodes or a map file",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<BenchCommand>();
         auto* nodes = app.add_option("--synthetic-nodes", c->synthetic_nodes, "Synthetic map size in nodes")
                           ->check(CLI::Range(std::uint64_t{2}, std::uint64_t{100000000}));
         app.add_option("--map", c->map, "Benchmark this map file instead")->excludes(nodes);
         app.add_option("--nodes-per-frame", c->nodes_per_frame, "Synthetic: segments per frame")
             ->check(CLI::Range(1, 100000))->capture_default_str();
         app.add_option("--dim", c->dim, "Synthetic: descriptor dimension")
             ->check(CLI::Range(1, 65536))->capture_default_str();
         app.add_option("--seed", c->seed, "Synthetic: random seed")->capture_default_str();
         app.add_flag("!--no-masks", c->masks, "Synthetic: no segment masks (smaller file)");
         app.add_option("--save-map", c->save_map, "Keep the map file written by save_map here");
         app.add_option("--min-seconds", c->min_seconds, "Repeat fast operations until this long")
             ->check(CLI::Range(0.0, 600.0))->capture_default_str();
         return [c, &json] { return Emit(RunBench(*c), json, FormatBench); };
       }},
      {"pano", "Cut an equirectangular panorama into perspective frames (horizontal wrap-around)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<PanoCommand>();
         app.add_option("panorama", c->panorama, "Equirectangular panorama image")->required();
         app.add_option("-o,--output", c->output_dir, "Folder for frame_000.png ... and pano.json")->required();
         // PanoSplitOptions as declared: --frames, --fov-deg (alias --fov),
         // --width, --height, --pitch-deg (alias --pitch), --first-yaw-deg
         // (alias --first-yaw); ranges checked at parse, naming the flag.
         AddDeclaredFlags(app, c->split);
         app.add_flag("--overwrite", c->overwrite, "Replace the frames of an earlier split in the folder");
         return [c, &json] { return Emit(RunPano(*c), json, FormatPano); };
       }},
      {"eval", "Evaluate: localization (Recall@1), association (Table I), navigation (closed loop, simulator), yaw (panorama)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<EvalLocalizationCommand>();
         app.require_subcommand(1);
         auto* loc = app.add_subcommand("localization", "Segment- and image-level Recall@1 of a query sequence");
         loc->add_option("--map-images", c->map_images, "Map image folder or files")->required();
         loc->add_option("--query-images", c->query_images, "Query image folder or files")->required();
         // --radius and --verify-frames: LocalizationEvalOptions::Describe.
         AddDeclaredFlags(*loc, c->eval, {.name_fields = true});
         SetsField(loc->add_option("--layers", c->eval.layers, "Layer counts to evaluate, each in [0, 8]")
                       ->delimiter(',')->capture_default_str(),
                   "layers");  // the range: LocalizationEvalOptions::IsValid
         auto inter = std::make_shared<std::string>("both");
         loc->add_option("--inter", *inter, "Inter-image edges: on, off or both")
             ->check(CLI::IsMember({"on", "off", "both"}))->capture_default_str();
         auto thresholds = std::make_shared<std::vector<std::string>>();
         loc->add_option("--inter-thresholds", *thresholds,
                         "Sweep: inter-image edges by Eq. 1 at each theta, e.g. none,0.95,0.9,0.85,0.8 "
                         "(none = no inter edges); replaces --inter")
             ->delimiter(',')
             ->check(CLI::Validator(
                 [](std::string& v) {
                   try { ParseInterThresholds({v}); } catch (const Error& e) { return std::string(e.what()); }
                   return std::string();
                 },
                 "none|THETA"));
         loc->add_option("--plot", c->plot, "Write the grid as a heatmap PNG (layers x thresholds)");
         loc->add_option("--plot-metric", c->plot_metric, "Heatmap of segment or image Recall@1")
             ->check(CLI::IsMember({"segment", "image"}))->capture_default_str();
         AddBuildFlags(*loc, c->eval.build);
         AddThreadsFlag(*loc, c->threads);
         auto a = std::make_shared<EvalAssociationCommand>();
         auto* as = app.add_subcommand("association",
                                       "Top-1 object instance / category accuracy of segment matching "
                                       "against ground-truth instance masks (paper Table I)");
         as->add_option("dataset", a->dataset, "Folder with images/, instances/ and categories.json")->required();
         // --min-iou, --min-area-fraction and --min-segment-area (today's
         // name): AssociationEvalOptions::Describe.
         AddDeclaredFlags(*as, a->eval);
         as->add_option("--compare-npy", a->compare_npy,
                        "Also evaluate the .npy descriptors of this folder on the same segments (repeatable)");
         as->add_flag("--matches", a->matches, "List every evaluated segment's match (--json)");
         AddBuildFlags(*as, a->eval.build);
         AddThreadsFlag(*as, a->threads);
         auto extra = std::make_shared<std::vector<NestedAction>>(AddNavigationEvals(app, json));
         return [c, a, as, inter, thresholds, extra, &json] {
           for (const NestedAction& kind : *extra) {
             if (kind.first->parsed()) return kind.second();
           }
           if (as->parsed()) {
             a->progress = !json;
             return Emit(RunEvalAssociation(*a), json, FormatEvalAssociation);
           }
           c->eval.inter = *inter == "on" ? std::vector<bool>{true}
                         : *inter == "off" ? std::vector<bool>{false} : std::vector<bool>{false, true};
           c->eval.inter_thresholds = ParseInterThresholds(*thresholds);
           c->progress = !json;
           return Emit(RunEvalLocalization(*c), json, FormatEvalLocalization);
         };
       }},
  };
}

}  // namespace robohop::cli
