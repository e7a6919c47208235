// robohop pano, and the panorama figure of `draw plan --pano`.
#include <filesystem>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/visualization/draw_pano.h"

namespace robohop::cli {

namespace fs = std::filesystem;

PanoReport RunPano(const PanoCommand& c) {
  Require(!c.output_dir.empty(), "-o/--output: a folder for the frames is required");
  PanoReport out;
  out.panorama = c.panorama;
  out.output_dir = c.output_dir;
  out.json = (fs::path(c.output_dir) / "pano.json").string();
  out.options = c.split;
  out.split = SplitPanoramaToFolder(c.panorama, c.output_dir, c.split, c.overwrite);
  return out;
}

namespace {
// Where view i was written.
std::string FramePath(const PanoReport& r, std::size_t i) {
  return (fs::path(r.output_dir) / r.split.files[i]).string();
}
}  // namespace

Json ResultJson(const PanoReport& r) {
  Json out;
  out["panorama"] = r.panorama;
  out["output"] = r.output_dir;
  out["json"] = r.json;
  out["fov_deg"] = r.options.fov_deg;
  out["pitch_deg"] = r.options.pitch_deg;
  out["width"] = r.options.width;
  out["height"] = r.options.height;
  out["pano_width"] = r.split.pano_size.width;
  out["pano_height"] = r.split.pano_size.height;
  Json frames = Json::array();
  for (std::size_t i = 0; i < r.split.views.size(); ++i)
    frames.push_back({{"path", FramePath(r, i)}, {"yaw_deg", r.split.views[i].yaw_deg}});
  out["frames"] = frames;
  return out;
}

std::string FormatPano(const PanoReport& r) {
  const std::size_t n = r.split.views.size();
  std::string out = fmt::format(
      "{} frames of {}x{} px, {:g} deg field of view, {:g} deg apart, written to {} ({} .. {}) with {}\n", n,
      r.options.width, r.options.height, r.options.fov_deg, 360.0 / static_cast<double>(n), r.output_dir,
      fs::path(FramePath(r, 0)).filename().string(), fs::path(FramePath(r, n - 1)).filename().string(), r.json);
  out += fmt::format("map them with: robohop map {} -o pano.db --close-loop\n", r.output_dir);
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
