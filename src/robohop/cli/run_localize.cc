// robohop localize / eval localization.
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/report/report.h"
#include "robohop/core/image_io.h"
#include "robohop/core/progress.h"
#include "robohop/evaluation/association_eval.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/heatmap.h"

namespace robohop::cli {

namespace fs = std::filesystem;

Json RunLocalize(const LocalizeCommand& c) {
  const TopologicalMap map = LoadMap(c.map);
  Require(map.NumFrames() > 0, c.map + ": the map has no frames");
  MapBuildOptions build = BuildOptionsOf(map);
  if (c.resize) build.size_policy = SizePolicy::kResize;
  // Checked before the images are processed.
  const LocalizerOptions lo = LocalizerOptionsForMap(build, c.localizer, c.threshold);
  RequireValid(lo, "invalid option");
  const std::vector<std::string> images = ListImages(c.images);
  ProgressBar bar("localizing", images.size(), c.progress ? -1 : 0);
  const auto queries = ProcessImageFiles(images, build, {map.frames[0].width, map.frames[0].height},
                                         bar.Callback(), c.threads);
  bar.Finish();
  const auto results = Localizer(map, lo).Localize(queries);
  Json out;
  out["map"] = c.map;
  out["layers"] = lo.layers;
  out["match_threshold"] = lo.match_threshold;
  Json arr = Json::array();
  for (const auto& r : results) arr.push_back(report::LocalizationJson(r));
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
      out += fmt::format("{}: frame {} ({} votes; {} of {} segments matched{})\n",
                         im["path"].get<std::string>(), im["frame"].get<std::uint32_t>(),
                         im["votes"].get<int>(), im["matches"].size(), im["segments"].get<int>(),
                         im["verified_matches"].get<int>() > 0
                             ? fmt::format("; {} verified keypoint matches", im["verified_matches"].get<int>())
                             : std::string());
    }
  }
  return out;
}

namespace {

// A threshold as JSON (rounded to 1e-6 so that 0.95f prints as 0.95), or null.
Json ThresholdJson(const std::optional<float>& t) {
  return t ? Json(std::round(static_cast<double>(*t) * 1e6) / 1e6) : Json(nullptr);
}

std::string ThresholdLabel(const Json& t) {
  return t.is_null() ? "none" : fmt::format("{:.2f}", t.get<double>());
}

}  // namespace

std::vector<std::optional<float>> ParseInterThresholds(const std::vector<std::string>& items) {
  // LocalizationEvalOptions::inter_thresholds as declared (the flag's own parse).
  LocalizationEvalOptions o;
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ",") + item;
  std::string error;
  try {
    fields::SetByName(o, "inter_thresholds", text);
  } catch (const Error& e) {
    error = e.what();
  }
  if (error.empty()) fields::CheckField(o, "inter_thresholds", &error);
  Require(error.empty(), "--inter-thresholds: " + error);
  return o.inter_thresholds;
}

Json RunEvalLocalization(const EvalLocalizationCommand& c) {
  RequireValid(c.eval, "invalid option");
  Require(c.plot_metric == "segment" || c.plot_metric == "image",
          "--plot-metric must be segment or image, got '" + c.plot_metric + "'");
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
  out["descriptor"] = AssociationDescriptorName(c.eval.build.describer);
  out["association"] = AssociationName(c.eval.build.graph.association);
  out["keypoints"] = fields::NameOf(c.eval.build.keypoints.method);
  out["verify_frames"] = c.eval.verify_frames;
  Json arr = Json::array();
  for (const auto& r : rows)
    arr.push_back({{"layers", r.layers}, {"inter", r.inter}, {"inter_threshold", ThresholdJson(r.inter_threshold)},
                   {"segment_recall_at_1", r.segment_recall_at_1},
                   {"image_recall_at_1", r.image_recall_at_1}, {"query_segments", r.query_segments},
                   {"map_inter_edges", r.map_inter_edges}, {"query_inter_edges", r.query_inter_edges},
                   {"verified_images", r.verified_images}});
  out["results"] = arr;
  // The grid: rows = layers (in the order given), columns = settings.
  const std::size_t n_layers = c.eval.layers.size();
  const std::size_t n_settings = rows.size() / n_layers;
  Json columns = Json::array();
  Json seg = Json::array(), img = Json::array();
  for (std::size_t s = 0; s < n_settings; ++s) columns.push_back(ThresholdJson(rows[s * n_layers].inter_threshold));
  for (std::size_t l = 0; l < n_layers; ++l) {
    Json seg_row = Json::array(), img_row = Json::array();
    for (std::size_t s = 0; s < n_settings; ++s) {
      seg_row.push_back(rows[s * n_layers + l].segment_recall_at_1);
      img_row.push_back(rows[s * n_layers + l].image_recall_at_1);
    }
    seg.push_back(seg_row);
    img.push_back(img_row);
  }
  if (!c.eval.inter_thresholds.empty()) out["inter_thresholds"] = columns;
  out["grid"] = {{"layers", c.eval.layers}, {"inter_thresholds", columns},
                 {"segment_recall_at_1", seg}, {"image_recall_at_1", img}};
  if (!c.plot.empty()) {
    HeatmapOptions h;
    const bool segment = c.plot_metric == "segment";
    // "day_left (200 images)" for a folder, "200 images" for a file list.
    auto name = [](const std::vector<std::string>& inputs, std::size_t n) {
      if (inputs.size() == 1) {
        fs::path p = fs::path(inputs[0]).lexically_normal();
        if (p.filename().empty()) p = p.parent_path();
        if (fs::is_directory(p)) return fmt::format("{} ({} images)", p.filename().string(), n);
      }
      return fmt::format("{} images", n);
    };
    h.title = fmt::format("{} Recall@1 (radius {}, {}): map {} vs query {}", segment ? "Segment" : "Image",
                          c.eval.radius, out["descriptor"].get<std::string>(), name(c.map_images, map_paths.size()),
                          name(c.query_images, query_paths.size()));
    h.x_label = "inter-image edge threshold (Eq. 1 theta; none = no inter-image edges)";
    h.y_label = "graph convolution layers";
    for (const auto& t : columns) h.x_ticks.push_back(ThresholdLabel(t));
    for (int l : c.eval.layers) h.y_ticks.push_back(std::to_string(l));
    std::vector<std::vector<double>> values;
    for (const auto& row : segment ? seg : img) values.push_back(row.get<std::vector<double>>());
    h.auto_range = true;
    WriteImage(c.plot, DrawHeatmap(values, h));
    out["plot"] = c.plot;
  }
  out["build_options"] = Json::parse(c.eval.build.ToJson());
  return out;
}

std::string FormatEvalLocalization(const Json& r) {
  std::string out = fmt::format("{} map images, {} query images, radius {} frames\n",
                                r["map_images"].get<std::size_t>(), r["query_images"].get<std::size_t>(),
                                r["radius"].get<int>());
  if (!r.contains("inter_thresholds")) {
    out += "layers  inter  segment R@1  image R@1\n";
    for (const auto& row : r["results"])
      out += fmt::format("{:>6}  {:>5}  {:>11.3f}  {:>9.3f}\n", row["layers"].get<int>(),
                         row["inter"].get<bool>() ? "on" : "off", row["segment_recall_at_1"].get<double>(),
                         row["image_recall_at_1"].get<double>());
  } else {
    const Json& g = r["grid"];
    auto table = [&](const char* metric, const char* title) {
      out += fmt::format("{} (rows: layers; columns: inter-image edge threshold)\n", title);
      out += fmt::format("{:>6}", "layers");
      for (const auto& t : g["inter_thresholds"]) out += fmt::format("  {:>6}", ThresholdLabel(t));
      out += "\n";
      for (std::size_t l = 0; l < g["layers"].size(); ++l) {
        out += fmt::format("{:>6}", g["layers"][l].get<int>());
        for (const auto& v : g[metric][l]) out += fmt::format("  {:>6.3f}", v.get<double>());
        out += "\n";
      }
    };
    table("segment_recall_at_1", "segment Recall@1");
    table("image_recall_at_1", "image Recall@1");
    out += "inter edges (map/query):";
    const std::size_t n_layers = g["layers"].size();
    for (std::size_t s = 0; s < g["inter_thresholds"].size(); ++s) {
      const auto& row = r["results"][s * n_layers];
      out += fmt::format("  {} {}/{}", ThresholdLabel(g["inter_thresholds"][s]),
                         row["map_inter_edges"].get<std::size_t>(), row["query_inter_edges"].get<std::size_t>());
    }
    out += "\n";
  }
  if (r.contains("plot")) out += fmt::format("heatmap written to {}\n", r["plot"].get<std::string>());
  return out;
}

}  // namespace robohop::cli
