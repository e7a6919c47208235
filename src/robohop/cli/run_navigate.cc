// robohop navigate: the closed loop of localize, plan, control on the
// simulator or an image source (folder, video, camera).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/flags.h"
#include "robohop/cli/model_commands.h"
#include "robohop/cli/navigation_commands.h"
#include "robohop/cli/run_folder.h"
#include "robohop/core/atomic_file.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/core/video.h"
#include "robohop/navigation/navigator.h"
#include "robohop/report/report.h"
#include "robohop/simulation/robot.h"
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

std::vector<NodeId> GoalsOf(const NavigateCommand& c, const TopologicalMap& map) {
  const int goals = int(!c.goal_nodes.empty()) + int(c.goal_frame.has_value() || c.goal_segment.has_value()) +
                    int(!c.goal_text.empty());
  RequireUsage(goals == 1, "navigate: give exactly one of --goal-node, --goal-frame with --goal-segment, --goal-text");
  if (!c.goal_nodes.empty()) {
    std::vector<NodeId> nodes;
    for (const std::uint32_t n : c.goal_nodes) {
      Require(n < map.NumNodes(), "--goal-node: " + std::to_string(n) + " is out of range (map has " +
                                      std::to_string(map.NumNodes()) + " nodes)");
      nodes.push_back(NodeId(n));
    }
    return nodes;
  }
  if (!c.goal_text.empty()) {
    MapClip clip = OpenMapClip(map, c.map, c.clip_model, c.device, false);
    return {navigation::NodeOfText(map, *clip.encoder, c.goal_text, clip.stuff.empty() ? nullptr : &clip.stuff)};
  }
  RequireUsage(c.goal_frame && c.goal_segment, "navigate: give --goal-frame with --goal-segment");
  return {navigation::NodeOfFrameSegment(map, *c.goal_frame, *c.goal_segment)};
}

// A non-empty --record folder is refused unless --overwrite, which removes
// only what a recorded run holds (its frames, top view and run.json): the
// rule of `sim teach -o` (PrepareRunFolder).
void PrepareRecordFolder(const NavigateCommand& c) {
  PrepareRunFolder(c.record_dir, "--record", c.overwrite, "recorded run", [](const std::filesystem::path& p) {
    const std::string name = p.filename().string();
    return (name.rfind("frame_", 0) == 0 && p.extension() == ".png") || name == "topdown.png" || name == "run.json";
  });
}

// Where the goal node is in the simulator world, from the teach run the
// map was made of (`sim teach -o DIR`, mapped from DIR/images): the
// instance most of its mask covers in DIR/instances/<its image>, and the
// geodesic field to that object, or to the teach pose of its image
// (DIR/poses.json) when the instance is no object (a wall). None, with why,
// when the map's frame is not an image of a teach run of this world.
struct SimGoal {
  std::string what;  // "chair (instance 17)" or "the teach pose of frame 12 (a wall)"
  std::optional<simulation::GeodesicField> field;
};
SimGoal GoalInWorld(const simulation::World& world, const TopologicalMap& map, NodeId goal, double robot_radius) {
  namespace fs = std::filesystem;
  const FrameId frame = map.nodes[goal.value].frame;
  const fs::path image(map.frames[frame.value].source_path);
  const fs::path root = image.parent_path().parent_path();
  const std::string poses_path = (root / "poses.json").string();
  std::error_code ec;
  if (image.parent_path().filename() != "images" || !fs::is_regular_file(poses_path, ec))
    return {"unknown: the goal's frame " + image.string() + " is not an image of a `sim teach` folder", {}};
  const std::string name = "images/" + image.filename().string();
  std::optional<simulation::Pose2D> pose;
  // Outside input, read whole before use: any shape but the one `sim teach`
  // writes (JSON or type errors) leaves the goal unknown, saying why.
  try {
    std::ifstream in(poses_path);
    const Json meta = Json::parse(in);
    if (!meta.is_object() || !meta.contains("world") ||
        meta["world"].value("seed", -1LL) != static_cast<long long>(world.options().seed))
      return {"unknown: " + poses_path + " is a teach run of another world seed", {}};
    for (const Json& p : meta.value("poses", Json::array()))
      if (p.value("image", "") == name) pose = simulation::Pose2D{p.value("x", 0.0), p.value("y", 0.0), p.value("yaw", 0.0)};
  } catch (const std::exception& e) {
    return {"unknown: " + poses_path + " is not a teach run's poses.json (" + e.what() + ")", {}};
  }
  const std::string ids_path = (root / "instances" / image.filename()).string();
  cv::Mat ids;
  try {
    if (fs::is_regular_file(ids_path, ec)) ids = ReadImageUnchanged(ids_path);
  } catch (const Error& e) {
    return {std::string("unknown: ") + e.what(), {}};
  }
  if (!pose || ids.empty() || ids.channels() != 1)
    return {"unknown: " + poses_path + " or " + ids_path + " lacks the goal's image " + name, {}};
  const cv::Mat mask = DecodeMask(map.segments[goal.value].mask);
  ids.convertTo(ids, CV_32S);
  if (ids.size() != mask.size()) cv::resize(ids, ids, mask.size(), 0, 0, cv::INTER_NEAREST);
  std::map<int, int> votes;
  for (int r = 0; r < ids.rows; ++r)
    for (int col = 0; col < ids.cols; ++col)
      if (mask.at<std::uint8_t>(r, col)) ++votes[ids.at<int>(r, col)];
  if (votes.empty()) return {"unknown: the goal's mask is empty", {}};
  const int id = std::max_element(votes.begin(), votes.end(),
                                  [](const auto& a, const auto& b) { return a.second < b.second; })->first;
  for (const simulation::SimObject& o : world.objects())
    if (o.instance_id == id)
      return {fmt::format("{} (instance {})", o.category, id), simulation::GeodesicField::ToObject(world, id, robot_radius)};
  return {fmt::format("the teach pose of frame {} (the goal segment shows {})", frame.value, world.CategoryOf(id)),
          simulation::GeodesicField::ToPoint(world, {pose->x, pose->y}, robot_radius)};
}

}  // namespace

Json FrameJson(const NavigateFrame& f) {
  Json line = report::NavigationStepJson(f.step);
  line["frame"] = f.frame;
  if (f.pose) {
    line["pose"] = {{"x", f.pose->x}, {"y", f.pose->y}, {"yaw", f.pose->yaw}};
    line["collided"] = f.collided;
  }
  return line;
}

NavigateReport RunNavigate(const NavigateCommand& c) {
  const int sources = int(c.sim) + int(!c.images.empty()) + int(!c.video.empty()) + int(c.camera.has_value());
  RequireUsage(sources == 1, "navigate: give exactly one of --sim, --images, --video, --camera");
  auto map = std::make_shared<const TopologicalMap>(LoadMap(c.map));
  Require(map->NumNodes() > 0, c.map + ": the map has no nodes");
  const std::vector<NodeId> goals = GoalsOf(c, *map);
  navigation::Navigator navigator(navigation::NavigationMap::Create(map, c.navigation_map), c.navigator);
  navigator.SetGoal(goals);

  // Simulator: the world of --seed, its teach run, and the robot eval
  // navigation drives (simulation::SimRobot: camera at the map's frame size,
  // unicycle, bumper reflex).
  std::optional<simulation::World> world;
  simulation::TeachRun teach;
  std::optional<simulation::SimRobot> robot;
  std::vector<simulation::Pose2D> trajectory;
  if (c.sim) {
    simulation::WorldOptions wo;
    wo.seed = c.seed;
    world = simulation::World::Generate(wo);
    teach = simulation::PlanTeachRun(*world, simulation::TeachOptions{});
    simulation::SimRobotOptions ro;
    ro.camera.width = navigator.map().frame_size().width;
    ro.camera.height = navigator.map().frame_size().height;
    robot.emplace(*world, ro, teach.poses.front());
    if (c.start) {
      try {
        robot->Reset(*c.start);
      } catch (const Error& e) {
        throw Error(std::string("--start: ") + e.what() + " in world seed " + std::to_string(c.seed));
      }
    }
    trajectory.push_back(robot->pose());
  }
  FrameSource source(c);
  if (!c.record_dir.empty()) PrepareRecordFolder(c);
  NavigateReport out;
  navigation::NavigationStep last;
  int collisions = 0;
  bool source_ended = false;
  for (int step = 0; step < c.max_steps; ++step) {
    const cv::Mat bgr = c.sim ? robot->Render().bgr : source.Next();
    if (bgr.empty()) {
      source_ended = true;
      break;
    }
    last = navigator.Step(bgr);
    const navigation::Command& cmd = last.command;
    // The step as every front end reports it (the ROS status too): in
    // discrete mode the localized frame is the tracked plan node's.
    NavigateFrame frame{step, report::ReportNavigationStep(last, &navigator.map().map())};
    if (c.sim) {
      // A final command (zero) is not driven, as in eval navigation: the
      // robot stays where it is (after a bump the reflex would turn it).
      bool collided = false;
      if (!last.Final()) {
        const simulation::SimRobot::Motion& m = robot->Step(cmd.v, cmd.omega);
        collided = m.collided;
        collisions += m.collided;
        trajectory.push_back(m.pose);
      }
      frame.pose = robot->pose();
      frame.collided = collided;
    }
    if (!c.record_dir.empty()) {
      const cv::Mat vis = DrawNavigationFrame(navigator.last_image(), navigator.last_observation(), cmd,
                                              navigator.goal_distances()->MaxFinite(), navigator.goals());
      WriteImage((std::filesystem::path(c.record_dir) / fmt::format("frame_{:05d}.png", step)).string(), vis,
                 "--record");
    }
    if (c.on_frame) c.on_frame(FrameJson(frame));
    out.frames.push_back(std::move(frame));
    if (last.Final()) break;
  }
  out.map = c.map;
  for (const NodeId n : goals) out.goals.push_back(n.value);
  out.mode = c.navigator.mode;
  if (!out.frames.empty()) out.final_state = navigation::ControlStateName(last.command.state);
  out.reason = navigation::StopReasonName(last.reason);
  if (out.frames.empty() && !c.sim) out.reason = "no frames from the source";
  // Still driving when the loop ended: the step limit, or the source, ended it.
  if (!out.frames.empty() && !last.Final()) out.reason = source_ended ? "the source ended" : "step limit";
  out.max_steps = c.max_steps;
  out.sim = c.sim;
  if (c.sim) {
    const simulation::Pose2D& pose = robot->pose();
    out.final_pose = pose;
    out.collisions = collisions;
    // The final geodesic distance to the goal, the first goal node's object
    // (none when unknown or unreachable; goal_in_world says which).
    const SimGoal g = GoalInWorld(*world, *map, goals.front(), robot->options().robot.radius);
    out.goal_in_world = g.what;
    const double d = g.field ? g.field->At({pose.x, pose.y}) : simulation::GeodesicField::kUnreachable;
    if (std::isfinite(d)) out.final_distance_m = d;
    if (!c.record_dir.empty()) {
      out.topdown = (std::filesystem::path(c.record_dir) / "topdown.png").string();
      WriteImage(out.topdown, simulation::DrawTopDown(*world, {teach.poses, trajectory}), "--record");
    }
  }
  if (!c.record_dir.empty()) {
    // The run beside its frames, for `serve --replay` (one file, whole or absent).
    AtomicFile run((std::filesystem::path(c.record_dir) / "run.json").string());
    run.Write(DumpJson(ResultJson(out), 1) + "\n");
    run.Commit();
  }
  return out;
}

Json ResultJson(const NavigateReport& r) {
  Json out = {{"map", r.map},
              {"goal_node", r.goals.front()},
              {"mode", fields::NameOf(r.mode)},
              {"frames", r.frames.size()},
              {"final_state", r.final_state},
              {"reason", r.reason},
              {"max_steps", r.max_steps}};
  if (r.goals.size() > 1) out["goal_nodes"] = r.goals;
  if (r.sim) {
    out["final_pose"] = {{"x", r.final_pose.x}, {"y", r.final_pose.y}, {"yaw", r.final_pose.yaw}};
    out["collisions"] = r.collisions;
    out["goal_in_world"] = r.goal_in_world;
    out["final_distance_m"] = r.final_distance_m ? Json(*r.final_distance_m) : Json(nullptr);
    if (!r.topdown.empty()) out["topdown"] = r.topdown;
  }
  Json commands = Json::array();
  for (const NavigateFrame& f : r.frames) commands.push_back(FrameJson(f));
  out["commands"] = std::move(commands);
  return out;
}

std::string FormatNavigate(const NavigateReport& r) {
  const std::string& reason = r.reason;
  std::string s = fmt::format("{} frames, final state {} ({})", r.frames.size(), r.final_state,
                              reason == "step limit"
                                  ? fmt::format("ended by the step limit, --max-steps {}", r.max_steps)
                                  : reason);
  if (r.sim) {
    const std::string& what = r.goal_in_world;
    if (r.final_distance_m)
      s += fmt::format(", {:.2f} m from the goal, {}, in the simulator", *r.final_distance_m, what);
    else if (what.rfind("unknown", 0) == 0)
      s += ", distance to the goal " + what;
    else
      s += ", the goal, " + what + ", cannot be reached from the final pose";
  }
  return s + "\n";
}

Subcommand NavigateSubcommand() {
  return {"navigate", "Navigate to a map node: localize, plan and control per frame (simulator, images, video, camera)",
          [](CLI::App& app, bool& json) -> std::function<int()> {
            auto c = std::make_shared<NavigateCommand>();
            app.add_option("map", c->map, "Map file")->required();
            app.add_option("--goal-node", c->goal_nodes,
                           "Goal node id, or a comma list of them: one goal set, as eval navigation's (the "
                           "simulator's goal_in_world is the first node's)")
                ->delimiter(',')->allow_extra_args(false);
            app.add_option("--goal-frame", c->goal_frame, "Goal frame (with --goal-segment)");
            app.add_option("--goal-segment", c->goal_segment, "Goal segment index within --goal-frame");
            app.add_option("--goal-text", c->goal_text, "Goal: the best CLIP match of this text (a map with CLIP vectors)");
            app.add_option("--clip-model", c->clip_model, "CLIP model folder for --goal-text (default: the map's)");
            AddDeviceFlag(app, c->device, "Device for the CLIP text encoder (--goal-text)");
            AddEnumFlag(app, "--mode", c->navigator.mode, "Controller");
            app.add_flag("--sim", c->sim, "Run in the simulator (world of --seed; map from `sim teach` + `map`)");
            app.add_option("--seed", c->seed, "Simulator world seed")->capture_default_str();
            auto start = std::make_shared<std::vector<double>>();
            app.add_option("--start", *start, "Simulator start pose x,y,yaw (default: the teach start)")
                ->delimiter(',')->expected(3);
            app.add_option("--images", c->images, "Image folder played in name order");
            app.add_option("--video", c->video, "Video file");
            app.add_option("--camera", c->camera, "Camera index (OpenCV)");
            AddDeclaredFlags(app, *c);  // --max-steps (NavigateCommand::Describe)
            AddNavigationMapFlags(app, c->navigation_map);  // --layers, --stuff-*-fraction, --retriangulate
            app.add_option("--record", c->record_dir, "Write first-person frames (and the top-down trajectory) here");
            app.add_flag("--overwrite", c->overwrite, "Replace the run recorded earlier in the --record folder");
            AddNavigatorFlags(app, c->navigator);  // --continuous-*, --discrete-*, --navigator-*, --controller
            return [c, start, &json] {
              if (start->size() == 3) c->start = simulation::Pose2D{(*start)[0], (*start)[1], (*start)[2]};
              c->on_frame = [&json](const Json& line) {
                if (json) std::cout << DumpJson(line) << "\n";
                else
                  std::cout << fmt::format("{:5d} {:<7} v={:.2f} omega={:+.3f} matches={} path={}\n",
                                           line["frame"].get<int>(), line["state"].get<std::string>(),
                                           line["v"].get<double>(), line["omega"].get<double>(),
                                           line["matches"].get<int>(), line["path_length"].get<int>());
              };
              const NavigateReport r = RunNavigate(*c);
              if (json) {
                Json j = ResultJson(r);
                j.erase("commands");  // already printed line by line
                std::cout << DumpJson(j) << "\n";
              } else {
                std::cout << FormatNavigate(r);
              }
              return 0;
            };
          }};
}

}  // namespace robohop::cli
