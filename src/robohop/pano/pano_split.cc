// Splitting a panorama into frames on disk, and the pano.json beside them.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/pano/pano.h"

namespace robohop {

namespace fs = std::filesystem;

bool PanoSplitOptions::IsValid(std::string* error) const {
  if (fields::CheckRanges(*this, error)) return true;
  if (error) *error = "pano option " + *error;
  return false;
}

std::vector<PanoView> PanoViews(const PanoSplitOptions& o) {
  std::string error;
  Require(o.IsValid(&error), error);
  std::vector<PanoView> views;
  for (int i = 0; i < o.frames; ++i) {
    PanoView v;
    v.yaw_deg = WrapDegrees(o.first_yaw_deg + 360.0 * i / o.frames);
    v.pitch_deg = o.pitch_deg;
    v.fov_deg = o.fov_deg;
    v.width = o.width;
    v.height = o.height;
    views.push_back(v);
  }
  return views;
}

std::string PanoFrameName(std::size_t index, std::size_t frames) {
  std::size_t digits = 3;
  for (std::size_t n = frames > 0 ? frames - 1 : 0; n >= 1000; n /= 10) ++digits;
  std::string num = std::to_string(index);
  if (num.size() < digits) num.insert(0, digits - num.size(), '0');
  return "frame_" + num + ".png";
}

void WritePanoSplit(const std::string& path, const PanoSplit& s) {
  nlohmann::json j;
  j["panorama"] = s.panorama;
  j["pano_width"] = s.pano_size.width;
  j["pano_height"] = s.pano_size.height;
  j["frames"] = s.views.size();
  if (!s.views.empty()) {
    j["fov_deg"] = s.views[0].fov_deg;
    j["pitch_deg"] = s.views[0].pitch_deg;
    j["width"] = s.views[0].width;
    j["height"] = s.views[0].height;
  }
  nlohmann::json views = nlohmann::json::array();
  for (std::size_t i = 0; i < s.views.size(); ++i) {
    const PanoView& v = s.views[i];
    views.push_back({{"file", i < s.files.size() ? s.files[i] : ""}, {"yaw_deg", v.yaw_deg},
                     {"pitch_deg", v.pitch_deg}, {"fov_deg", v.fov_deg}, {"width", v.width},
                     {"height", v.height}});
  }
  j["views"] = views;
  std::ofstream f(path);
  Require(f.good(), path + ": cannot write");
  f << j.dump(2) << "\n";
  Require(f.good(), path + ": writing failed");
}

PanoSplit ReadPanoSplit(const std::string& path) {
  std::ifstream f(path);
  Require(f.good(), path + ": cannot read (no such file?)");
  PanoSplit s;
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    s.panorama = j.at("panorama").get<std::string>();
    s.pano_size = {j.at("pano_width").get<int>(), j.at("pano_height").get<int>()};
    for (const auto& v : j.at("views")) {
      PanoView view;
      view.yaw_deg = v.at("yaw_deg").get<double>();
      view.pitch_deg = v.value("pitch_deg", 0.0);
      view.fov_deg = v.at("fov_deg").get<double>();
      view.width = v.at("width").get<int>();
      view.height = v.at("height").get<int>();
      Require(view.width > 0 && view.height > 0 && view.fov_deg > 0 && view.fov_deg < 180,
              "a view has a non-positive size or a field of view outside (0, 180)");
      s.views.push_back(view);
      s.files.push_back(v.value("file", std::string()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not a robohop pano.json (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  Require(s.pano_size.width > 0 && s.pano_size.height > 0, path + ": pano_width/pano_height must be positive");
  Require(!s.views.empty(), path + ": no views");
  return s;
}

PanoSplit SplitPanoramaToFolder(const std::string& pano_path, const std::string& dir,
                                const PanoSplitOptions& options, bool overwrite) {
  std::string error;
  Require(options.IsValid(&error), error);
  const cv::Mat pano = ReadImage(pano_path);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    Require(fs::is_directory(dir, ec), dir + ": exists and is not a folder");
    std::vector<fs::path> frames, others;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (!HasImageExtension(e.path().string())) continue;
      const std::string name = e.path().filename().string();
      (name.rfind("frame_", 0) == 0 && e.path().extension() == ".png" ? frames : others).push_back(e.path());
    }
    // Other images would end up in a map of the folder.
    Require(others.empty(), dir + ": holds other images (" + (others.empty() ? "" : others.front().filename().string()) +
                                ", ...); give an empty folder");
    Require(frames.empty() || overwrite, dir + ": already holds frames (" +
                                             (frames.empty() ? "" : frames.front().filename().string()) +
                                             ", ...); give an empty folder or --overwrite");
    for (const fs::path& p : frames) fs::remove(p, ec);
  } else {
    fs::create_directories(dir, ec);
    Require(!ec, dir + ": cannot create the folder (" + ec.message() + ")");
  }
  PanoSplit split;
  split.panorama = fs::absolute(pano_path).lexically_normal().string();  // usable from any folder
  split.pano_size = pano.size();
  split.views = PanoViews(options);
  for (std::size_t i = 0; i < split.views.size(); ++i) {
    const std::string name = PanoFrameName(i, split.views.size());
    const std::string path = (fs::path(dir) / name).string();
    WriteImage(path, RenderPanoView(pano, split.views[i]), "pano");
    split.files.push_back(name);
  }
  WritePanoSplit((fs::path(dir) / "pano.json").string(), split);
  return split;
}

}  // namespace robohop
