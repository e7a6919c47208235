// robohop localize / eval localization.
#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/progress.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {

Json RunLocalize(const LocalizeCommand& c) {
  std::string error;
  Require(c.localizer.IsValid(&error), "invalid option: " + error);
  const TopologicalMap map = LoadMap(c.map);
  Require(map.NumFrames() > 0, c.map + ": the map has no frames");
  MapBuildOptions build = MapBuildOptions::FromJson(map.build_options_json);
  if (c.resize) build.size_policy = SizePolicy::kResize;
  const std::vector<std::string> images = ListImages(c.images);
  ProgressBar bar("localizing", images.size(), c.progress ? -1 : 0);
  const auto queries = ProcessImageFiles(images, build, {map.frames[0].width, map.frames[0].height},
                                         bar.Callback(), c.threads);
  bar.Finish();
  LocalizerOptions lo = c.localizer;
  lo.query_graph = build.graph;
  lo.query_graph.close_loop = false;
  const auto results = Localizer(map, lo).Localize(queries);
  Json out;
  out["map"] = c.map;
  out["layers"] = lo.layers;
  out["match_threshold"] = lo.match_threshold;
  Json arr = Json::array();
  for (const auto& r : results) {
    Json matches = Json::array();
    for (const auto& m : r.matches)
      matches.push_back({{"segment", m.query_segment}, {"node", m.node.value},
                         {"frame", m.frame.value}, {"similarity", m.similarity}});
    arr.push_back({{"path", r.path},
                   {"frame", r.frame ? Json(r.frame->value) : Json(nullptr)},
                   {"votes", r.votes},
                   {"segments", r.segments},
                   {"matches", matches}});
  }
  out["images"] = arr;
  return out;
}

std::string FormatLocalize(const Json& r) {
  std::string out;
  for (const auto& im : r["images"]) {
    if (im["frame"].is_null()) {
      out += fmt::format("{}: not localized (0 of {} segments matched)\n", im["path"].get<std::string>(),
                         im["segments"].get<int>());
    } else {
      out += fmt::format("{}: frame {} ({} votes; {} of {} segments matched)\n",
                         im["path"].get<std::string>(), im["frame"].get<std::uint32_t>(),
                         im["votes"].get<int>(), im["matches"].size(), im["segments"].get<int>());
    }
  }
  return out;
}

Json RunEvalLocalization(const EvalLocalizationCommand& c) {
  std::string error;
  Require(c.eval.IsValid(&error), "invalid option: " + error);
  const auto map_paths = ListImages(c.map_images);
  const auto query_paths = ListImages(c.query_images);
  ProgressBar bar("processing", map_paths.size() + query_paths.size(), c.progress ? -1 : 0);
  const std::size_t n_map = map_paths.size();
  const auto map_frames = ProcessImageFiles(map_paths, c.eval.build, {}, bar.Callback(), c.threads);
  const auto queries = ProcessImageFiles(
      query_paths, c.eval.build, {map_frames[0].frame.width, map_frames[0].frame.height},
      [&](std::size_t done, std::size_t) { bar.Update(n_map + done); return true; }, c.threads);
  bar.Finish();
  const auto rows = EvaluateLocalization(map_frames, queries, c.eval);
  Json out;
  out["radius"] = c.eval.radius;
  out["map_images"] = map_paths.size();
  out["query_images"] = query_paths.size();
  Json arr = Json::array();
  for (const auto& r : rows)
    arr.push_back({{"layers", r.layers}, {"inter", r.inter},
                   {"segment_recall_at_1", r.segment_recall_at_1},
                   {"image_recall_at_1", r.image_recall_at_1}, {"query_segments", r.query_segments}});
  out["results"] = arr;
  out["build_options"] = Json::parse(c.eval.build.ToJson());
  return out;
}

std::string FormatEvalLocalization(const Json& r) {
  std::string out = fmt::format("{} map images, {} query images, radius {} frames\n",
                                r["map_images"].get<std::size_t>(), r["query_images"].get<std::size_t>(),
                                r["radius"].get<int>());
  out += "layers  inter  segment R@1  image R@1\n";
  for (const auto& row : r["results"])
    out += fmt::format("{:>6}  {:>5}  {:>11.3f}  {:>9.3f}\n", row["layers"].get<int>(),
                       row["inter"].get<bool>() ? "on" : "off", row["segment_recall_at_1"].get<double>(),
                       row["image_recall_at_1"].get<double>());
  return out;
}

}  // namespace robohop::cli
