// robohop navigate: the closed loop of localize, plan, control on the
// simulator or an image source (folder, video, camera).
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "robohop/cli/flags.h"
#include "robohop/cli/model_commands.h"
#include "robohop/cli/navigation_commands.h"
#include "robohop/core/atomic_file.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/video.h"
#include "robohop/navigation/navigator.h"
#include "robohop/report/report.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw_navigation.h"

namespace robohop::cli {

namespace {

// Frames from one of the sources, or an empty Mat when it ends.
class FrameSource {
 public:
  explicit FrameSource(const NavigateCommand& c) {
    if (!c.images.empty()) {
      files_ = ListImages({c.images});
      Require(!files_.empty(), "--images: no images in " + c.images);
    } else if (!c.video.empty()) {
      video_ = OpenVideoFile(c.video, "--video");
    } else if (c.camera) {
      video_ = OpenCamera(*c.camera, "--camera");
    }
  }
  cv::Mat Next() {
    if (!files_.empty()) return next_ < files_.size() ? ReadImage(files_[next_++]) : cv::Mat();
    return video_ ? video_->Next() : cv::Mat();
  }

 private:
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  std::unique_ptr<VideoSource> video_;
};

NodeId GoalOf(const NavigateCommand& c, const TopologicalMap& map) {
  const int goals = int(c.goal_node.has_value()) + int(c.goal_frame.has_value() || c.goal_segment.has_value()) +
                    int(!c.goal_text.empty());
  RequireUsage(goals == 1, "navigate: give exactly one of --goal-node, --goal-frame with --goal-segment, --goal-text");
  if (c.goal_node) {
    Require(*c.goal_node < map.NumNodes(),
            "--goal-node: out of range (map has " + std::to_string(map.NumNodes()) + " nodes)");
    return NodeId(*c.goal_node);
  }
  if (!c.goal_text.empty()) {
    MapClip clip = OpenMapClip(map, c.map, c.clip_model, c.device, false);
    return nav::NodeOfText(map, *clip.encoder, c.goal_text, clip.stuff.empty() ? nullptr : &clip.stuff);
  }
  RequireUsage(c.goal_frame && c.goal_segment, "navigate: give --goal-frame with --goal-segment");
  return nav::NodeOfFrameSegment(map, *c.goal_frame, *c.goal_segment);
}

}  // namespace

Json RunNavigate(const NavigateCommand& c) {
  const int sources = int(c.sim) + int(!c.images.empty()) + int(!c.video.empty()) + int(c.camera.has_value());
  RequireUsage(sources == 1, "navigate: give exactly one of --sim, --images, --video, --camera");
  auto map = std::make_shared<const TopologicalMap>(LoadMap(c.map));
  Require(map->NumNodes() > 0, c.map + ": the map has no nodes");
  const NodeId goal = GoalOf(c, *map);
  nav::Navigator navigator(nav::NavigationMap::Create(map, c.navigation_map), c.navigator);
  navigator.SetGoal({goal});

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
    cam.width = navigator.map().frame_size().width;
    cam.height = navigator.map().frame_size().height;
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
  Json frames = Json::array();
  nav::NavigationStep last;
  int collisions = 0;
  for (int step = 0; step < c.max_steps; ++step) {
    const cv::Mat bgr = c.sim ? renderer->Render(pose).bgr : source.Next();
    if (bgr.empty()) break;
    last = navigator.Step(bgr);
    const nav::Command& cmd = last.command;
    Json line = report::NavigationStepJson(last);
    line["frame"] = step;
    if (c.sim) {
      const sim::StepResult r = sim::StepUnicycle(*world, pose, cmd.v, cmd.omega, robot);
      collisions += r.collided;
      pose = r.pose;
      trajectory.push_back(pose);
      line["pose"] = {{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}};
      line["collided"] = r.collided;
    }
    if (!c.record_dir.empty()) {
      const cv::Mat vis = DrawNavigationFrame(navigator.last_image(), navigator.last_observation(), cmd,
                                              navigator.goal_distances()->MaxFinite(), navigator.goals());
      WriteImage((std::filesystem::path(c.record_dir) / fmt::format("frame_{:05d}.png", step)).string(), vis,
                 "--record");
    }
    if (c.on_frame) c.on_frame(line);
    frames.push_back(line);
    if (last.Final()) break;
  }
  Json out = {{"map", c.map},
              {"goal_node", goal.value},
              {"mode", nav::ControllerModeName(c.navigator.mode)},
              {"frames", frames.size()},
              {"final_state", frames.empty() ? "none" : nav::ControlStateName(last.command.state)},
              {"reason", nav::StopReasonName(last.reason)}};
  if (frames.empty() && !c.sim) out["reason"] = "no frames from the source";
  if (c.sim) {
    out["final_pose"] = {{"x", pose.x}, {"y", pose.y}, {"yaw", pose.yaw}};
    out["collisions"] = collisions;
    if (!c.record_dir.empty()) {
      const std::string path = (std::filesystem::path(c.record_dir) / "topdown.png").string();
      WriteImage(path, sim::DrawTopDown(*world, {teach.poses, trajectory}), "--record");
      out["topdown"] = path;
    }
  }
  out["commands"] = frames;
  if (!c.record_dir.empty()) {
    // The run beside its frames, for `serve --replay` (one file, whole or absent).
    AtomicFile run((std::filesystem::path(c.record_dir) / "run.json").string());
    run.Write(DumpJson(out, 1) + "\n");
    run.Commit();
  }
  return out;
}

std::string FormatNavigate(const Json& r) {
  return fmt::format("{} frames, final state {} ({})\n", r["frames"].get<int>(), r["final_state"].get<std::string>(),
                     r["reason"].get<std::string>());
}

Subcommand NavigateSubcommand() {
  return {"navigate", "Navigate to a map node: localize, plan and control per frame (simulator, images, video, camera)",
          [](CLI::App& app, bool& json) -> std::function<int()> {
            auto c = std::make_shared<NavigateCommand>();
            app.add_option("map", c->map, "Map file")->required();
            app.add_option("--goal-node", c->goal_node, "Goal node id");
            app.add_option("--goal-frame", c->goal_frame, "Goal frame (with --goal-segment)");
            app.add_option("--goal-segment", c->goal_segment, "Goal segment index within --goal-frame");
            auto mode = std::make_shared<std::string>("continuous");
            app.add_option("--goal-text", c->goal_text, "Goal: the best CLIP match of this text (a map with CLIP vectors)");
            app.add_option("--clip-model", c->clip_model, "CLIP model folder for --goal-text (default: the map's)");
            app.add_option("--device", c->device, "cpu or cuda (--goal-text)")->capture_default_str();
            app.add_option("--mode", *mode, "continuous or discrete")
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
            app.add_option("--layers", c->navigation_map.layers, "Aggregation layers")->check(CLI::Range(0, 8))->capture_default_str();
            AddPlanningGraphFlags(app, c->navigation_map);
            app.add_option("--record", c->record_dir, "Write first-person frames (and the top-down trajectory) here");
            AddControllerFlag(app, c->navigator);
            return [c, start, mode, &json] {
              c->navigator.mode = nav::ParseControllerMode(*mode);
              if (start->size() == 3) c->start = sim::Pose2D{(*start)[0], (*start)[1], (*start)[2]};
              c->on_frame = [&json](const Json& line) {
                if (json) std::cout << DumpJson(line) << "\n";
                else
                  std::cout << fmt::format("{:5d} {:<7} v={:.2f} omega={:+.3f} matches={} path={}\n",
                                           line["frame"].get<int>(), line["state"].get<std::string>(),
                                           line["v"].get<double>(), line["omega"].get<double>(),
                                           line["matches"].get<int>(), line["path_length"].get<int>());
              };
              Json r = RunNavigate(*c);
              r.erase("commands");  // already printed line by line
              if (json) std::cout << DumpJson(r) << "\n";
              else std::cout << FormatNavigate(r);
              return 0;
            };
          }};
}

}  // namespace robohop::cli
