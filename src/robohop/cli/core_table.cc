// The core subcommands: mapping, planning, localization, drawing, export,
// benchmarks, panoramas and the map-quality evaluations (see subcommand.h).
#include <iostream>

#include "robohop/cli/flags.h"
#include "robohop/cli/subcommand.h"
#include "robohop/core/error.h"
#include "robohop/export/export.h"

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
         app.add_option("--image-list", c->image_list,
                        "A text file naming the images, one path a line (blank lines and lines starting with # "
                        "are ignored; relative paths are relative to the list file's folder)");
         app.add_option("--shard", c->shard,
                        "Build shard K of N (0 <= K < N; auto/N takes K from SLURM_ARRAY_TASK_ID, else "
                        "JOB_COMPLETION_INDEX) into the folder -o as shard-KKKKK-of-NNNNN.db; a finished shard "
                        "is not redone; join the shards with robohop merge --shards");
         app.add_option("--bag", c->bag, "A ROS 1 bag: map the images of --topic (a recorded drive)");
         app.add_option("--topic", c->topic, "Image topic of --bag (sensor_msgs/Image or CompressedImage)");
         AddDeclaredFlags(app, *c);  // --every (MapCommand::Describe)
         app.add_option("-o,--output", c->output, "Map file to write (with --shard: the shard folder)")->required();
         app.add_flag("--append", c->append, "Add the images as new frames of an existing map");
         app.add_flag("--overwrite", c->overwrite, "Replace an existing map file (with --shard: rebuild the shard)");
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
      {"index", "Build a map's retrieval index and store it in the map file (localize, serve, Python, ROS load it)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<IndexCommand>();
         app.add_option("map", c->map, "Map file")->required();
         // IndexOptions as declared: --method (alias --index FACTORY),
         // --nprobe, --ef-search, --auto-threshold-nodes; the layers of the
         // node rows as localize's (--layers).
         AddDeclaredFlags(app, c->index, {.skip = {"stored"}});
         AddDeclaredFlags(app, c->localizer, {.only = {"layers"}});
         app.add_option("--rows", c->rows, "What to index: nodes (Eq. 2 aggregated, as localize) or clip")
             ->default_str("nodes");
         return [c, &json] { return Emit(RunIndex(*c), json, FormatIndex); };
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
         // With a panorama image: the frames' field of view, PanoSplitOptions::fov_deg
         // as declared, --pano-fov-deg (today's --pano-fov).
         auto views = std::make_shared<PanoSplitOptions>();
         views->fov_deg = c->pano_fov;
         AddDeclaredFlags(*plan, *views,
                          {.prefix = "pano", .aliases = {{"fov_deg", "--pano-fov"}}, .only = {"fov_deg"},
                           .on_set = [c, views] { c->pano_fov = views->fov_deg; }});
         plan->callback([c] { c->kind = DrawCommand::Kind::kPlan; });
         return [c, &json] { return Emit(RunDraw(*c), json, FormatDraw); };
       }},
      {"export", "Export a map as GraphML, an edge list or NumPy .npz (networkx, Gephi, numpy)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<ExportCommand>();
         app.add_option("map", c->map, "Map file")->required();
         app.add_option("-o,--output", c->output, "File to write (default: the map's path with the format's extension)");
         // ExportOptions as declared (export/export.h): --format.
         auto options = std::make_shared<ExportOptions>();
         AddDeclaredFlags(app, *options, {.on_set = [c, options] {
                            c->format = options->format ? ExportFormatName(*options->format) : "";
                          }});
         return [c, &json] { return Emit(RunExport(*c), json, FormatExport); };
       }},
      {"bench", "Time each map operation (one thread) on a synthetic map of N nodes or a map file",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<BenchCommand>();
         // --synthetic-nodes, --nodes-per-frame, --dim, --seed, --min-seconds:
         // BenchCommand::Describe.
         CLI::Option* nodes = AddDeclaredFlags(app, *c).at(0);
         app.add_option("--map", c->map, "Benchmark this map file instead")->excludes(nodes);
         app.add_flag("!--no-masks", c->masks, "Synthetic: no segment masks (smaller file)");
         app.add_option("--save-map", c->save_map, "Keep the map file written by save_map here");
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
         // --radius, --layers, --inter (on, off or both), --inter-thresholds
         // (none or a theta each) and --verify-frames:
         // LocalizationEvalOptions::Describe; --plot and --plot-metric:
         // EvalLocalizationCommand::Describe.
         AddDeclaredFlags(*loc, c->eval, {.name_fields = true});
         AddDeclaredFlags(*loc, *c);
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
         return [c, a, as, extra, &json] {
           for (const NestedAction& kind : *extra) {
             if (kind.first->parsed()) return kind.second();
           }
           if (as->parsed()) {
             a->progress = !json;
             return Emit(RunEvalAssociation(*a), json, FormatEvalAssociation);
           }
           c->progress = !json;
           return Emit(RunEvalLocalization(*c), json, FormatEvalLocalization);
         };
       }},
  };
}

}  // namespace robohop::cli
