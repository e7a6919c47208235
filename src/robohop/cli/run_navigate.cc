// robohop navigate: the closed loop of localize, plan, control on the
// simulator or an image source (folder, video, camera).
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "robohop/cli/navigation_commands.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/localization/localizer.h"
#include "robohop/navigation/goal_distances.h"
#include "robohop/navigation/localize_frame.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {

NavigateCommand::NavigateCommand() {
  // The settings `eval navigation` uses for the classical pipeline.
  const NavigationEvalOptions tuned;
  continuous = tuned.continuous;
  discrete = tuned.discrete;
}

namespace {

// Frames from one of the sources, or an empty Mat when it ends.
class FrameSource {
 public:
  explicit FrameSource(const NavigateCommand& c) {
    if (!c.images.empty()) {
      files_ = ListImages({c.images});
      Require(!files_.empty(), "--images: no images in " + c.images);
    } else if (!c.video.empty()) {
      Require(capture_.open(c.video), "--video: cannot open " + c.video);
    } else if (c.camera) {
      Require(capture_.open(*c.camera), "--camera: cannot open camera " + std::to_string(*c.camera));
    }
  }
  cv::Mat Next() {
    if (!files_.empty()) return next_ < files_.size() ? ReadImage(files_[next_++]) : cv::Mat();
    cv::Mat frame;
    if (capture_.isOpened()) capture_.read(frame);
    return frame;
  }

 private:
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  cv::VideoCapture capture_;
};

// The observation with its matches filled by path length (green = near
// the goal, red = far), the target outlined, and the command written on top.
cv::Mat DrawFrame(const cv::Mat& bgr, const nav::Observation& obs, const nav::Command& cmd, int max_length) {
  cv::Mat out = bgr.clone();
  cv::Mat overlay = out.clone();
  for (const nav::SegmentMatch& m : cmd.matches) {
    const double t = m.path_length < 0 ? 0.0 : std::min(1.0, m.path_length / std::max(1.0, double(max_length)));
    const cv::Scalar colour(0, 255 * (1 - t), 255 * t);
    const cv::Mat mask = DecodeMask(obs.segments[m.segment].mask);
    if (mask.size() == overlay.size()) overlay.setTo(colour, mask);
    cv::circle(out, {int(obs.segments[m.segment].centroid_x), int(obs.segments[m.segment].centroid_y)}, 3, colour,
               cv::FILLED);
  }
  cv::addWeighted(overlay, 0.45, out, 0.55, 0, out);
  cv::putText(out, fmt::format("{} v={:.2f} w={:+.2f}", nav::ControlStateName(cmd.state), cmd.v, cmd.omega),
              {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
  return out;
}

}  // namespace

Json RunNavigate(const NavigateCommand& c) {
  const int sources = int(c.sim) + int(!c.images.empty()) + int(!c.video.empty()) + int(c.camera.has_value());
  Require(sources == 1, "navigate: give exactly one of --sim, --images, --video, --camera");
  Require(c.mode == "continuous" || c.mode == "discrete", "--mode: continuous or discrete, got " + c.mode);
  const TopologicalMap map = LoadMap(c.map);
  Require(map.NumNodes() > 0, c.map + ": the map has no nodes");
  NodeId goal;
  if (c.goal_node) {
    Require(*c.goal_node < map.NumNodes(), "--goal-node: out of range (map has " + std::to_string(map.NumNodes()) + " nodes)");
    goal = NodeId(*c.goal_node);
  } else {
    Require(c.goal_frame && c.goal_segment, "navigate: give --goal-node or --goal-frame with --goal-segment");
    Require(*c.goal_frame < map.NumFrames(), "--goal-frame: out of range");
    const auto [first, last] = map.FrameNodes(FrameId(*c.goal_frame));
    Require(first.value + *c.goal_segment < last.value, "--goal-segment: out of range for that frame");
    goal = NodeId(first.value + *c.goal_segment);
  }
  const NavigationEvalOptions tuned;  // the stuff fractions `eval navigation` uses
  const MapBuildOptions build = MapBuildOptions::FromJson(map.build_options_json.empty() ? "{}" : map.build_options_json);
  LocalizerOptions loc;
  loc.layers = c.layers;
  const Matrix node_h = Localizer(map, loc).MapDescriptors();
  const TopologicalMap graph = nav::PlanningGraphWithout(
      map, nav::FlagLargeSegments(map, tuned.stuff_area_fraction, tuned.stuff_width_fraction));
  const Planner planner(graph, PlanMode::kIntraDt);
  const nav::GoalDistances distances(planner, {goal});
  FrameProcessor processor(build);
  const cv::Size size(map.frames.front().width, map.frames.front().height);

  // Simulator state.
  std::optional<sim::World> world;
  std::optional<sim::Renderer> renderer;
  sim::TeachRun teach;
  sim::Pose2D pose;
  sim::RobotOptions robot;
  std::vector<sim::Pose2D> trajectory;
  if (c.sim) {
    sim::WorldOptions wo;
    wo.seed = c.seed;
    world = sim::World::Generate(wo);
    teach = sim::PlanTeachRun(*world, sim::TeachOptions{});
    sim::CameraOptions cam;
    cam.width = size.width;
    cam.height = size.height;
    renderer.emplace(*world, cam);
    pose = c.start ? *c.start : teach.poses.front();
    trajectory.push_back(pose);
  }
  FrameSource source(c);
  if (!c.record_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(c.record_dir, ec);
    Require(!ec, "--record: cannot create " + c.record_dir);
  }
  std::optional<nav::ContinuousController> cont;
  std::optional<nav::DiscreteController> disc;
  if (c.mode == "continuous") cont.emplace(map, node_h, distances, c.continuous);
  Json frames = Json::array();
  std::string final_state = "none";
  int collisions = 0;
  for (int step = 0; step < c.max_steps; ++step) {
    cv::Mat bgr = c.sim ? renderer->Render(pose).bgr : source.Next();
    if (bgr.empty()) break;
    FrameObservation processed = processor.ProcessImage(bgr, "", size);
    const cv::Mat shown = c.record_dir.empty() ? cv::Mat() : processed.image;  // shares the pixels
    const nav::Observation obs = nav::MakeObservation(std::move(processed), build.graph, c.layers);
    nav::Command cmd;
    if (c.mode == "discrete" && !disc) {
      std::vector<NodeId> plan =
          nav::PlanFromObservation(map, node_h, planner, obs, c.discrete.match_threshold, {goal});
      if (plan.empty()) {
        cmd.state = nav::ControlState::kLost;
        cmd.omega = c.discrete.search_omega;
      } else {
        disc.emplace(map, node_h, std::move(plan), c.discrete);
      }
    }
    if (cont) cmd = cont->Step(obs);
    else if (disc) cmd = disc->Step(obs);
    final_state = nav::ControlStateName(cmd.state);
    Json line = {{"frame", step}, {"state", final_state}, {"v", cmd.v}, {"omega", cmd.omega},
                 {"matches", cmd.matches.size()}};
    if (cmd.localized_frame) line["localized_frame"] = cmd.localized_frame->value;
    if (cmd.target) line["target_node"] = cmd.target->value;
    if (c.sim) {
      const sim::StepResult r = sim::StepUnicycle(*world, pose, cmd.v, cmd.omega, robot);
      collisions += r.collided;
      pose = r.pose;
      trajectory.push_back(pose);
      line["pose"] = {{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}};
      line["collided"] = r.collided;
    }
    if (!c.record_dir.empty()) {
      const cv::Mat vis = DrawFrame(shown, obs, cmd, distances.MaxFinite());
      const std::string path = (std::filesystem::path(c.record_dir) / fmt::format("frame_{:05d}.png", step)).string();
      Require(cv::imwrite(path, vis), "--record: cannot write " + path);
    }
    if (c.on_frame) c.on_frame(line);
    frames.push_back(line);
    if (cmd.state == nav::ControlState::kDone || cmd.state == nav::ControlState::kFailed) break;
  }
  Json out = {{"map", c.map}, {"goal_node", goal.value}, {"mode", c.mode}, {"frames", frames.size()},
              {"final_state", final_state}};
  if (c.sim) {
    out["final_pose"] = {{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}};
    out["collisions"] = collisions;
    if (!c.record_dir.empty()) {
      const std::string path = (std::filesystem::path(c.record_dir) / "topdown.png").string();
      Require(cv::imwrite(path, sim::DrawTopDown(*world, {teach.poses, trajectory})), "--record: cannot write " + path);
      out["topdown"] = path;
    }
  }
  out["commands"] = frames;
  return out;
}

std::string FormatNavigate(const Json& r) {
  return fmt::format("{} frames, final state {}\n", r["frames"].get<int>(), r["final_state"].get<std::string>());
}

Subcommand NavigateSubcommand() {
  return {"navigate", "Navigate to a map node: localize, plan and control per frame (simulator, images, video, camera)",
          [](CLI::App& app, bool& json) -> std::function<int()> {
            auto c = std::make_shared<NavigateCommand>();
            app.add_option("map", c->map, "Map file")->required();
            app.add_option("--goal-node", c->goal_node, "Goal node id");
            app.add_option("--goal-frame", c->goal_frame, "Goal frame (with --goal-segment)");
            app.add_option("--goal-segment", c->goal_segment, "Goal segment index within --goal-frame");
            app.add_option("--mode", c->mode, "continuous or discrete")
                ->check(CLI::IsMember({"continuous", "discrete"}))->capture_default_str();
            app.add_flag("--sim", c->sim, "Run in the simulator (world of --seed; map from `sim teach` + `map`)");
            app.add_option("--seed", c->seed, "Simulator world seed")->capture_default_str();
            auto start = std::make_shared<std::vector<double>>();
            app.add_option("--start", *start, "Simulator start pose x,y,yaw (default: the teach start)")
                ->delimiter(',')->expected(3);
            app.add_option("--images", c->images, "Image folder played in name order");
            app.add_option("--video", c->video, "Video file");
            app.add_option("--camera", c->camera, "Camera index (OpenCV)");
            app.add_option("--max-steps", c->max_steps, "Most frames")->check(CLI::Range(1, 10000000))->capture_default_str();
            app.add_option("--layers", c->layers, "Aggregation layers")->check(CLI::Range(0, 8))->capture_default_str();
            app.add_option("--record", c->record_dir, "Write first-person frames (and the top-down trajectory) here");
            return [c, start, &json] {
              if (start->size() == 3) c->start = sim::Pose2D{(*start)[0], (*start)[1], (*start)[2]};
              c->on_frame = [&json](const Json& line) {
                if (json) std::cout << line.dump() << "\n";
                else
                  std::cout << fmt::format("{:5d} {:<7} v={:.2f} omega={:+.3f}\n", line["frame"].get<int>(),
                                           line["state"].get<std::string>(), line["v"].get<double>(),
                                           line["omega"].get<double>());
              };
              Json r = RunNavigate(*c);
              r.erase("commands");  // already printed line by line
              if (json) std::cout << r.dump() << "\n";
              else std::cout << FormatNavigate(r);
              return 0;
            };
          }};
}

}  // namespace robohop::cli
