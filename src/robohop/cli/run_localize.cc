// robohop localize / eval localization.
#include <cmath>
#include <cstdio>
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

LocalizeReport RunLocalize(const LocalizeCommand& c) {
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
  LocalizeReport out;
  out.map = c.map;
  out.sessions = map.NumSessions();
  out.options = lo;
  // The index `robohop index` stored in the map when it is current.
  const Localizer localizer(map, lo, c.map, [](const std::string& w) {
    std::fprintf(stderr, "robohop: warning: %s\n", w.c_str());
  });
  out.index = localizer.IndexMethod();
  out.index_stored = localizer.IndexFromStore();
  out.images = localizer.Localize(queries);
  return out;
}

localization::StoredIndexReport RunIndex(const IndexCommand& c) {
  RequireValid(c.index, "invalid option");
  Require(c.rows == "nodes" || c.rows == "clip", "--rows must be nodes or clip, got '" + c.rows + "'");
  RequireValid(c.localizer, "invalid option");
  const TopologicalMap map = LoadMap(c.map, MapParts{.masks = false});
  Require(map.NumNodes() > 0, c.map + ": the map has no nodes");
  const bool clip = c.rows == "clip";
  Require(!clip || map.clip.has_value(), c.map + ": the map has no CLIP vectors (--rows clip needs a CLIP map)");
  const int layers = clip ? 0 : c.localizer.layers;
  const Matrix rows = clip ? localization::ClipIndexRows(map) : localization::NodeIndexRows(map, layers);
  return localization::StoreIndex(c.map, map, clip ? localization::kClipIndexName : localization::kNodeIndexName,
                                  layers, rows, c.index);
}

Json ResultJson(const localization::StoredIndexReport& r) {
  return {{"map", r.map},     {"rows", r.name},     {"method", r.method}, {"nodes", r.rows}, {"dim", r.dim},
          {"layers", r.layers}, {"bytes", r.bytes}, {"build_s", r.build_s}};
}

std::string FormatIndex(const localization::StoredIndexReport& r) {
  return fmt::format("{}: stored the {} index of its {} {} ({}-dim{}) in {:.2f} s: {} bytes ({:.1f} per row)\n",
                     r.map, r.method, r.rows, r.name == localization::kClipIndexName ? "CLIP vectors" : "nodes",
                     r.dim, r.name == localization::kClipIndexName ? "" : fmt::format(", {} layers", r.layers),
                     r.build_s, r.bytes, r.rows ? static_cast<double>(r.bytes) / static_cast<double>(r.rows) : 0.0);
}

Json ResultJson(const LocalizeReport& r) {
  Json out;
  out["map"] = r.map;
  out["layers"] = r.options.layers;
  out["match_threshold"] = r.options.match_threshold;
  out["index"] = {{"method", r.index}, {"stored", r.index_stored}};
  Json arr = Json::array();
  for (const QueryLocalization& q : r.images) arr.push_back(report::LocalizationJson(q));
  out["images"] = arr;
  return out;
}

std::string FormatLocalize(const LocalizeReport& r) {
  std::string out;
  for (const QueryLocalization& im : r.images) {
    if (!im.frame) {
      out += fmt::format("{}: not localized (0 of {} segments matched)\n", im.path, im.segments);
    } else {
      // A merged map: the session the image localized in (its name, else its index).
      const std::string session =
          r.sessions > 1 && im.session
              ? fmt::format(" in session {}", im.session_name.empty() ? std::to_string(*im.session) : im.session_name)
              : std::string();
      out += fmt::format("{}: frame {}{} ({} votes; {} of {} segments matched{})\n", im.path, im.frame->value,
                         session, im.votes, im.matches.size(), im.segments,
                         im.verified_matches > 0
                             ? fmt::format("; {} verified keypoint matches", im.verified_matches)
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

namespace {

// A sweep's grid: rows = layers (in the order given), columns = settings.
struct LocalizationGrid {
  std::vector<std::optional<float>> columns;           // each setting's inter-edge threshold
  std::vector<std::vector<double>> segment, image;     // Recall@1 [layer][setting]
};

LocalizationGrid GridOf(const LocalizationEvalOptions& options, const std::vector<LocalizationEvalRow>& rows) {
  const std::size_t n_layers = options.layers.size();
  const std::size_t n_settings = rows.size() / n_layers;
  LocalizationGrid g;
  for (std::size_t s = 0; s < n_settings; ++s) g.columns.push_back(rows[s * n_layers].inter_threshold);
  g.segment.resize(n_layers);
  g.image.resize(n_layers);
  for (std::size_t l = 0; l < n_layers; ++l)
    for (std::size_t s = 0; s < n_settings; ++s) {
      g.segment[l].push_back(rows[s * n_layers + l].segment_recall_at_1);
      g.image[l].push_back(rows[s * n_layers + l].image_recall_at_1);
    }
  return g;
}

Json ColumnsJson(const LocalizationGrid& g) {
  Json out = Json::array();
  for (const std::optional<float>& t : g.columns) out.push_back(ThresholdJson(t));
  return out;
}

}  // namespace

EvalLocalizationReport RunEvalLocalization(const EvalLocalizationCommand& c) {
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
  EvalLocalizationReport out;
  out.options = c.eval;
  out.map_images = map_paths.size();
  out.query_images = query_paths.size();
  out.rows = EvaluateLocalization(map_frames, queries, c.eval);
  if (!c.plot.empty()) {
    const LocalizationGrid g = GridOf(c.eval, out.rows);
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
                          c.eval.radius, AssociationDescriptorName(c.eval.build.describer),
                          name(c.map_images, map_paths.size()), name(c.query_images, query_paths.size()));
    h.x_label = "inter-image edge threshold (Eq. 1 theta; none = no inter-image edges)";
    h.y_label = "graph convolution layers";
    for (const std::optional<float>& t : g.columns) h.x_ticks.push_back(ThresholdLabel(ThresholdJson(t)));
    for (int l : c.eval.layers) h.y_ticks.push_back(std::to_string(l));
    h.auto_range = true;
    WriteImage(c.plot, DrawHeatmap(segment ? g.segment : g.image, h));
    out.plot = c.plot;
  }
  return out;
}

Json ResultJson(const EvalLocalizationReport& report) {
  const LocalizationEvalOptions& o = report.options;
  Json out;
  out["radius"] = o.radius;
  out["map_images"] = report.map_images;
  out["query_images"] = report.query_images;
  out["descriptor"] = AssociationDescriptorName(o.build.describer);
  out["association"] = AssociationName(o.build.graph.association);
  out["keypoints"] = fields::NameOf(o.build.keypoints.method);
  out["verify_frames"] = o.verify_frames;
  out["index"] = {{"method", o.index.method}, {"nprobe", o.index.nprobe}, {"ef_search", o.index.ef_search}};
  Json arr = Json::array();
  for (const LocalizationEvalRow& r : report.rows)
    arr.push_back({{"layers", r.layers}, {"inter", r.inter}, {"inter_threshold", ThresholdJson(r.inter_threshold)},
                   {"segment_recall_at_1", r.segment_recall_at_1},
                   {"image_recall_at_1", r.image_recall_at_1}, {"query_segments", r.query_segments},
                   {"map_inter_edges", r.map_inter_edges}, {"query_inter_edges", r.query_inter_edges},
                   {"verified_images", r.verified_images}});
  out["results"] = arr;
  const LocalizationGrid g = GridOf(o, report.rows);
  const Json columns = ColumnsJson(g);
  if (!o.inter_thresholds.empty()) out["inter_thresholds"] = columns;
  out["grid"] = {{"layers", o.layers}, {"inter_thresholds", columns},
                 {"segment_recall_at_1", g.segment}, {"image_recall_at_1", g.image}};
  if (!report.plot.empty()) out["plot"] = report.plot;
  out["build_options"] = Json::parse(o.build.ToJson());
  return out;
}

std::string FormatEvalLocalization(const EvalLocalizationReport& report) {
  const LocalizationEvalOptions& o = report.options;
  std::string out = fmt::format("{} map images, {} query images, radius {} frames\n", report.map_images,
                                report.query_images, o.radius);
  if (o.inter_thresholds.empty()) {
    out += "layers  inter  segment R@1  image R@1\n";
    for (const LocalizationEvalRow& row : report.rows)
      out += fmt::format("{:>6}  {:>5}  {:>11.3f}  {:>9.3f}\n", row.layers, row.inter ? "on" : "off",
                         row.segment_recall_at_1, row.image_recall_at_1);
  } else {
    const LocalizationGrid g = GridOf(o, report.rows);
    auto table = [&](const std::vector<std::vector<double>>& values, const char* title) {
      out += fmt::format("{} (rows: layers; columns: inter-image edge threshold)\n", title);
      out += fmt::format("{:>6}", "layers");
      for (const std::optional<float>& t : g.columns) out += fmt::format("  {:>6}", ThresholdLabel(ThresholdJson(t)));
      out += "\n";
      for (std::size_t l = 0; l < o.layers.size(); ++l) {
        out += fmt::format("{:>6}", o.layers[l]);
        for (const double v : values[l]) out += fmt::format("  {:>6.3f}", v);
        out += "\n";
      }
    };
    table(g.segment, "segment Recall@1");
    table(g.image, "image Recall@1");
    out += "inter edges (map/query):";
    const std::size_t n_layers = o.layers.size();
    for (std::size_t s = 0; s < g.columns.size(); ++s) {
      const LocalizationEvalRow& row = report.rows[s * n_layers];
      out += fmt::format("  {} {}/{}", ThresholdLabel(ThresholdJson(g.columns[s])), row.map_inter_edges,
                         row.query_inter_edges);
    }
    out += "\n";
  }
  if (!report.plot.empty()) out += fmt::format("heatmap written to {}\n", report.plot);
  return out;
}

}  // namespace robohop::cli
