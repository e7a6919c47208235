// robohop pano, and the panorama figure of `draw plan --pano`.
#include <filesystem>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/visualization/draw_pano.h"

namespace robohop::cli {

namespace fs = std::filesystem;

Json RunPano(const PanoCommand& c) {
  Require(!c.output_dir.empty(), "-o/--output: a folder for the frames is required");
  const PanoSplit split = SplitPanoramaToFolder(c.panorama, c.output_dir, c.split, c.overwrite);
  Json out;
  out["panorama"] = c.panorama;
  out["output"] = c.output_dir;
  out["json"] = (fs::path(c.output_dir) / "pano.json").string();
  out["fov_deg"] = c.split.fov_deg;
  out["pitch_deg"] = c.split.pitch_deg;
  out["width"] = c.split.width;
  out["height"] = c.split.height;
  out["pano_width"] = split.pano_size.width;
  out["pano_height"] = split.pano_size.height;
  Json frames = Json::array();
  for (std::size_t i = 0; i < split.views.size(); ++i)
    frames.push_back({{"path", (fs::path(c.output_dir) / split.files[i]).string()},
                      {"yaw_deg", split.views[i].yaw_deg}});
  out["frames"] = frames;
  return out;
}

std::string FormatPano(const Json& r) {
  const auto& frames = r["frames"];
  std::string out = fmt::format(
      "{} frames of {}x{} px, {:g} deg field of view, {:g} deg apart, written to {} ({} .. {}) with {}\n",
      frames.size(), r["width"].get<int>(), r["height"].get<int>(), r["fov_deg"].get<double>(),
      360.0 / static_cast<double>(frames.size()), r["output"].get<std::string>(),
      fs::path(frames.front()["path"].get<std::string>()).filename().string(),
      fs::path(frames.back()["path"].get<std::string>()).filename().string(), r["json"].get<std::string>());
  out += fmt::format("map them with: robohop map {} -o pano.db --close-loop\n", r["output"].get<std::string>());
  return out;
}

cv::Mat DrawPanoPlanFigure(const TopologicalMap& map, const PlanResult& plan, PlanMode mode,
                           const std::string& pano, double pano_fov) {
  Require(fs::exists(pano), "--pano " + pano + ": no such file or folder");
  fs::path json_path = pano;
  if (fs::is_directory(json_path)) json_path /= "pano.json";
  std::vector<PanoView> views;
  cv::Mat panorama;
  if (json_path.extension() == ".json") {
    const PanoSplit split = ReadPanoSplit(json_path.string());
    // The panorama path as written by `robohop pano`, else beside the json.
    fs::path image = split.panorama;
    if (!fs::exists(image) && image.is_relative()) image = json_path.parent_path() / image;
    panorama = ReadImage(image.string());
    Require(panorama.size() == split.pano_size,
            image.string() + ": the panorama is not the size " + json_path.string() + " was made for");
    views = split.views;
    Require(views.size() == map.NumFrames(),
            fmt::format("--pano {}: {} frames in the split but {} in the map (build the map from the "
                        "split's folder alone)",
                        json_path.string(), views.size(), map.NumFrames()));
  } else {
    Require(map.NumFrames() > 0, "--pano: the map has no frames");
    panorama = ReadImage(pano);
    PanoSplitOptions o;
    o.frames = static_cast<int>(map.NumFrames());
    o.fov_deg = pano_fov;
    o.width = map.frames[0].width;
    o.height = map.frames[0].height;
    RequireValid(o, "--pano-fov / map frames");
    views = PanoViews(o);
  }
  const char* title = mode == PlanMode::kIntraDt ? "Intra-DT plan" : mode == PlanMode::kIntraAll ? "Intra-All plan" : "DA-All plan";
  return DrawPanoPlan(map, plan, panorama, views, title);
}

}  // namespace robohop::cli
