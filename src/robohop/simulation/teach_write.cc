// WriteTeachRun: renders every pose and writes the data set folder that
// `robohop eval association` reads, plus poses.json to regenerate the world.
#include <filesystem>
#include <fstream>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::simulation {
namespace fs = std::filesystem;
namespace {


void WriteJson(const fs::path& path, const nlohmann::json& json) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    Require(out.good(), "cannot write " + tmp.string());
    out << json.dump(1) << "\n";
    Require(out.good(), "cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  Require(!ec, "cannot write " + path.string() + ": " + ec.message());
}

}  // namespace

void WriteTeachRun(const World& world, const TeachRun& run, const CameraOptions& camera,
                   const std::string& dir, const ProgressCallback& progress) {
  Require(!run.poses.empty() && run.poses.size() == run.path_m.size(),
          "teach run: needs poses with one path_m each");
  Require(run.poses.size() <= 99999, "teach run: at most 99999 images");
  const fs::path root(dir);
  for (const char* sub : {"images", "instances"}) {
    std::error_code ec;
    fs::create_directories(root / sub, ec);
    Require(!ec, "cannot create " + (root / sub).string() + ": " + ec.message());
  }
  Renderer renderer(world, camera);
  std::set<int> seen;
  nlohmann::json poses = nlohmann::json::array();
  cv::Mat ids16;
  for (std::size_t k = 0; k < run.poses.size(); ++k) {
    const Pose2D& pose = run.poses[k];
    const RenderedFrame& frame = renderer.Render(pose);
    double max_id = 0;
    cv::minMaxLoc(frame.instance_ids, nullptr, &max_id);
    Require(max_id <= 65535, "teach run: instance ids above 65535 do not fit a 16-bit PNG");
    frame.instance_ids.convertTo(ids16, CV_16U);
    for (int r = 0; r < frame.instance_ids.rows; ++r) {
      const int* row = frame.instance_ids.ptr<int>(r);
      for (int c = 0; c < frame.instance_ids.cols; ++c)
        if (row[c] > 0) seen.insert(row[c]);
    }
    const std::string name = fmt::format("{:05d}.png", k);
    WriteImage((root / "images" / name).string(), frame.bgr);
    WriteImage((root / "instances" / name).string(), ids16);
    poses.push_back({{"image", "images/" + name}, {"x", pose.x}, {"y", pose.y},
                     {"yaw", pose.yaw}, {"path_m", run.path_m[k]}});
    if (progress && !progress(k + 1, run.poses.size())) throw Error("teach run: cancelled");
  }
  nlohmann::json categories = nlohmann::json::object();
  for (int id : seen) categories[std::to_string(id)] = world.CategoryOf(id);
  WriteJson(root / "categories.json", categories);

  const WorldOptions& w = world.options();
  nlohmann::json meta = {
      {"world", {{"seed", w.seed}, {"rooms", w.rooms}, {"min_objects", w.min_objects},
                 {"max_objects", w.max_objects}, {"cell_size", w.cell_size},
                 {"change", w.change}, {"change_seed", w.change_seed},
                 {"objects", world.objects().size()}}},
      {"camera", {{"width", camera.width}, {"height", camera.height},
                  {"hfov_deg", camera.hfov_deg}, {"height_m", camera.height_m}}},
      {"teach", {{"waypoints", run.options.waypoints}, {"step_m", run.options.step_m},
                 {"robot_radius", run.options.robot_radius}}},
      {"poses", poses}};
  WriteJson(root / "poses.json", meta);
}

}  // namespace robohop::simulation
