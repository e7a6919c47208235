// The `robohop._robohop` extension, second part: the Navigator (the closed
// loop of localize, plan and control, navigation::Navigator) and the simulator
// (`robohop.sim`: seeded indoor worlds, renderer, unicycle, geodesics).
#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>

#include <opencv2/imgproc.hpp>
#include <pybind11/stl.h>

#include "bind.h"
#include "bind_options.h"
#include "robohop/core/error.h"
#include "robohop/core/fields.h"
#include "robohop/navigation/navigator.h"
#include "robohop/navigation/observation.h"
#include "robohop/report/report.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/robot.h"

namespace robohop::python {

namespace {

struct PyNavigationMap {
  MapPtr map;
  std::shared_ptr<const navigation::NavigationMap> nav;
};

struct PyNavigator {
  MapPtr map;
  std::shared_ptr<const navigation::NavigationMap> nav;
  std::unique_ptr<navigation::Navigator> navigator;
  ExclusiveUse use;  // one episode's state: concurrent calls raise RuntimeError
};

struct PyWorld {
  std::shared_ptr<simulation::World> world;
  simulation::CameraOptions camera;
  simulation::RobotOptions robot;
  bool bumper_recovery = true;  // its robots' default (World.robot)
  std::unique_ptr<simulation::Renderer> renderer;  // made on the first render
  ObjectLock lock;                          // render: the renderer's buffers
};

struct PyFrame {
  cv::Mat bgr, ids, depth;
};

PyFrame CopyFrame(const simulation::RenderedFrame& r) {
  PyFrame f;
  f.bgr = r.bgr.clone();
  f.ids = r.instance_ids.clone();
  f.depth = r.depth.clone();
  return f;
}

// robohop.sim.Robot: the simulated robot (simulation::SimRobot) on a World's world.
struct PyRobot {
  std::shared_ptr<simulation::World> world;  // kept alive with the robot
  std::unique_ptr<simulation::SimRobot> robot;
  ExclusiveUse use;  // one robot's state: concurrent calls raise RuntimeError
};

using Pose = std::tuple<double, double, double>;

simulation::Pose2D ToPose(const Pose& p) { return {std::get<0>(p), std::get<1>(p), std::get<2>(p)}; }
Pose FromPose(const simulation::Pose2D& p) { return {p.x, p.y, p.yaw}; }

// sim.World's keywords: simulation::SimWorldOptions, the declared fields of
// the world, its camera, its unicycle and bumper_recovery by their own names
// (height_m or camera_height_m, radius or robot_radius: the aliases).
const std::vector<PyOption>& WorldKeywords() {
  static const std::vector<PyOption> options = PyOptions<simulation::SimWorldOptions>(Naming::kKeyword);
  return options;
}
// World.robot's keywords: SimRobotOptions' (bumper_recovery; camera_* and
// robot_* default to the world's camera and unicycle).
const std::vector<PyOption>& RobotKeywords() {
  static const std::vector<PyOption> options = PyOptions<simulation::SimRobotOptions>(Naming::kKeyword);
  return options;
}

template <typename Options>
void CheckOptions(const Options& o, const char* what) {
  std::string error;
  if (!o.IsValid(&error)) throw py::value_error(std::string(what) + ": " + error);
}

std::shared_ptr<const navigation::NavigationMap> MakeNavigationMap(const MapPtr& map, const navigation::NavigationMapOptions& o) {
  if (!map) throw py::type_error("map: expected a robohop.Map");
  Require(map->descriptors.cols() > 0, "the map was loaded without vectors (Map.load(path, vectors=True))");
  CheckOptions(o, "invalid navigation map option");
  py::gil_scoped_release release;
  return navigation::NavigationMap::Create(map, o);
}

// NavigationMap(map, **options) and Navigator(map, **options): each keyword
// a declared field of navigation::NavigationMapOptions (its Describe),
// through the one helper (bind_options.h); the others keep the struct's
// defaults. An unknown name is a TypeError listing the valid ones, a value
// of the wrong type a TypeError, out of range a ValueError, naming it.
navigation::NavigationMapOptions NavigationMapOptionsOf(const py::kwargs& options, const std::string& what) {
  navigation::NavigationMapOptions o;
  SetFromKwargs(o, options, what);
  return o;
}

// The navigation map options' help() lines, from the declaration.
const std::string& NavigationMapOptionsHelp() {
  static const std::string help = OptionsHelp(PyOptions<navigation::NavigationMapOptions>(Naming::kKeyword));
  return help;
}

// NavigationMap's docstring: the signature with each option's default, then
// one line per option (doc, range, unit).
const std::string& NavigationMapDoc() {
  static const std::string doc = [] {
    std::string sig = "NavigationMap(map, *";
    for (const PyOption& o : PyOptions<navigation::NavigationMapOptions>(Naming::kKeyword))
      sig += ", " + o.name + "=" + o.python_default;
    return sig + ")\nThe keywords are the navigation map options (navigation::NavigationMapOptions, `robohop options`);\n"
                 "an unknown one raises TypeError listing them, a value out of range ValueError:" +
           NavigationMapOptionsHelp();
  }();
  return doc;
}

// Navigator's docstring; with a Map, the navigation map options are its
// keywords too (from the declaration).
const std::string& NavigatorDoc() {
  static const std::string doc =
      "Navigator(map: Map | NavigationMap, mode='continuous'|'discrete', *, start_threshold=None,\n"
      "max_unlocalized_steps=80, controller=None, **navigation_map_options)\n"
      "controller: a dict of controller options by name, e.g. {'continuous.tau': 6,\n"
      "'discrete.done_frames': 2, 'continuous.goal_lock': False} (robohop.controller_option_names()\n"
      "lists them; a value of the wrong type raises TypeError, one out of the controllers' ranges\n"
      "ValueError, naming it).\n"
      "With a Map, the other keywords are the navigation map options (as NavigationMap's; with a\n"
      "NavigationMap they are its own):" +
      NavigationMapOptionsHelp();
  return doc;
}

std::unique_ptr<PyNavigator> MakeNavigator(MapPtr map, std::shared_ptr<const navigation::NavigationMap> nav_map,
                                           const std::string& mode, std::optional<float> start_threshold,
                                           int max_unlocalized_steps, const py::object& controller) {
  if (mode != "continuous" && mode != "discrete")
    throw py::value_error("mode: expected 'continuous' or 'discrete', got '" + mode + "'");
  navigation::NavigatorOptions o;
  o.mode = navigation::ParseControllerMode(mode, "mode");
  o.start_threshold = start_threshold;
  o.max_unlocalized_steps = max_unlocalized_steps;
  // The controller options by their declared names (SetNavigatorOption's).
  if (!controller.is_none()) SetFromDict(o, controller, "controller");
  CheckOptions(o, "invalid navigator option");
  auto n = std::make_unique<PyNavigator>();
  n->map = std::move(map);
  n->nav = std::move(nav_map);
  n->navigator = std::make_unique<navigation::Navigator>(n->nav, o);
  return n;
}

py::object OptionalId(const std::optional<std::uint32_t>& v) { return v ? py::object(py::int_(*v)) : py::none(); }

}  // namespace

void BindNavigation(py::module_& m) {
  py::class_<PyNavigationMap>(m, "NavigationMap", R"doc(
What navigation needs of a map, computed once and shareable by any number of
Navigators: node descriptors aggregated over `layers` (Eq. 2), the planning
graph without stuff (nodes covering more than stuff_area_fraction of their
image or wider than stuff_width_fraction of it), the map's processing options.)doc")
      .def(py::init([](MapPtr map, const py::kwargs& options) {
             return PyNavigationMap{map, MakeNavigationMap(map, NavigationMapOptionsOf(options, "NavigationMap"))};
           }),
           py::arg("map"), NavigationMapDoc().c_str())
      .def_property_readonly("map", [](const PyNavigationMap& n) { return n.map; }, "The robohop.Map it was made of.")
      .def_property_readonly("layers", [](const PyNavigationMap& n) { return n.nav->layers(); },
                             "Eq. 2 aggregation layers of the node descriptors.")
      .def_property_readonly(
          "stuff",
          [](const PyNavigationMap& n) {
            std::vector<std::uint8_t> v(n.nav->stuff().begin(), n.nav->stuff().end());
            return OwnedArray<std::uint8_t>(std::move(v)).attr("astype")("bool");
          },
          "(N,) bool: nodes left out of planning as stuff.");

  m.def("controller_option_names", &navigation::NavigatorOptionNames,
        "The names Navigator(controller={...}) accepts: 'continuous.<field>', 'discrete.<field>', "
        "'navigator.<field>' (sorted).");
  m.def(
      "controller_options",
      [] { return OptionDicts(PyOptions<navigation::NavigatorOptions>(Naming::kField)); },
      "Every controller option as a dict: name (the declared name, the key of Navigator(controller=)), alias,\n"
      "field, type, default (text), range, unit, doc (the C++ declaration; "
      "`robohop options` prints the same).");

  py::class_<navigation::NavigationStep>(m, "NavigationStep", "One step of the loop: the command and what it rests on.")
      .def_property_readonly("v", [](const navigation::NavigationStep& s) { return s.command.v; }, "Forward speed (m/s).")
      .def_property_readonly("omega", [](const navigation::NavigationStep& s) { return s.command.omega; },
                             "Turn rate (rad/s, counter-clockwise positive).")
      .def_property_readonly("state", [](const navigation::NavigationStep& s) { return navigation::ControlStateName(s.command.state); },
                             "'lost', 'track', 'hop', 'search', 'move', 'done', 'failed', 'stopped' or 'idle'.")
      .def_property_readonly("reason", [](const navigation::NavigationStep& s) { return navigation::StopReasonName(s.reason); },
                             "Why the command is zero ('none' while driving, 'goal reached', 'goal unreachable', ...).")
      .def_property_readonly("final", &navigation::NavigationStep::Final, "True when the command is zero from now on.")
      .def_property_readonly("step", [](const navigation::NavigationStep& s) { return s.step; },
                             "Frames since the goal was set (this one included).")
      .def_property_readonly("matches", [](const navigation::NavigationStep& s) { return s.command.matches.size(); },
                             "Number of observed segments matched to map nodes for this command.")
      .def_property_readonly(
          "matched_nodes",
          [](const navigation::NavigationStep& s) {
            std::vector<std::int64_t> v;
            for (const auto& mt : s.command.matches) v.push_back(mt.node.value);
            return OwnedArray<std::int64_t>(std::move(v));
          },
          "(M,) int64: the map node of each match.")
      .def_property_readonly("path_length", [](const navigation::NavigationStep& s) { return s.path_length; },
                             "Hops left to the goal; -1 unknown.")
      .def_property_readonly(
          "localized_frame",
          [](const navigation::NavigationStep& s) { return OptionalId(report::ReportNavigationStep(s).localized_frame); },
          "The map frame the step localizes in, or None: continuous, the voted frame; discrete, the frame of the\n"
          "plan node tracked (report::ReportNavigationStep, as to_dict(), navigate --json and the ROS status).")
      .def_property_readonly(
          "target_node",
          [](const navigation::NavigationStep& s) {
            return OptionalId(s.command.target ? std::optional<std::uint32_t>(s.command.target->value) : std::nullopt);
          },
          "Discrete mode: the plan node tracked, or None.")
      .def("to_dict", [](const navigation::NavigationStep& s) { return JsonToPython(report::NavigationStepJson(s).dump()); },
           "The step as `robohop navigate --json` prints it (report::NavigationStepJson; without the line's\n"
           "\"frame\", and the simulator's \"pose\" and \"collided\"), as a dict.")
      .def("to_json", [](const navigation::NavigationStep& s) { return report::NavigationStepJson(s).dump(); },
           "The step as `robohop navigate --json` prints it, as a JSON string.")
      .def("__repr__", [](const navigation::NavigationStep& s) {
        return "<robohop.NavigationStep " + std::to_string(s.step) + ": " + navigation::ControlStateName(s.command.state) +
               " v=" + std::to_string(s.command.v) + " omega=" + std::to_string(s.command.omega) + ">";
      });

  py::class_<PyNavigator>(m, "Navigator", R"doc(
The closed loop of RoboHop navigation (navigation::Navigator): set a goal (map
nodes), then one step per camera frame gives a unicycle command.

    navigator = robohop.Navigator(m, mode="discrete")
    navigator.set_goal(m.node_of(frame=120, segment=3))
    while True:
        s = navigator.step(camera_bgr)        # or step(masks, descriptors)
        robot.drive(s.v, s.omega)
        if s.final: break                     # s.state, s.reason say why

One episode's state; not thread-safe (make one per robot): a call while
another call on the same Navigator is in flight raises RuntimeError. Steps
release the GIL.)doc")
      .def(py::init([](const py::object& map, const std::string& mode, std::optional<float> start_threshold,
                       int max_unlocalized_steps, const py::object& controller, const py::kwargs& options) {
             if (py::isinstance<PyNavigationMap>(map)) {
               if (!options.empty())
                 throw py::type_error("Navigator: " + std::string(py::str(options.begin()->first)) +
                                      ": a NavigationMap's options are its own (NavigationMap(m, ...)); give the "
                                      "Map to set them here");
               const PyNavigationMap& nav_map = map.cast<const PyNavigationMap&>();
               return MakeNavigator(nav_map.map, nav_map.nav, mode, start_threshold, max_unlocalized_steps, controller);
             }
             if (!py::isinstance<TopologicalMap>(map))
               throw py::type_error("map: expected a robohop.Map or robohop.NavigationMap, got " +
                                    std::string(py::str(py::type::of(map).attr("__name__"))));
             const MapPtr m = map.cast<MapPtr>();
             auto nav_map = MakeNavigationMap(m, NavigationMapOptionsOf(options, "Navigator"));
             return MakeNavigator(m, nav_map, mode, start_threshold, max_unlocalized_steps, controller);
           }),
           py::arg("map"), py::arg("mode") = "continuous", py::kw_only(), py::arg("start_threshold") = py::none(),
           py::arg("max_unlocalized_steps") = navigation::NavigatorOptions{}.max_unlocalized_steps,
           py::arg("controller") = py::none(), NavigatorDoc().c_str())
      .def_property_readonly("mode", [](const PyNavigator& n) { return navigation::ControllerModeName(n.navigator->options().mode); },
                             "The controller: 'continuous' or 'discrete'.")
      .def(
          "set_goal",
          [](PyNavigator& n, const py::object& goals) {
            const ExclusiveUse::Hold hold(n.use, "Navigator.set_goal");
            const auto g = NodeIdsArg(goals, "goals", n.map->NumNodes());
            py::gil_scoped_release release;
            n.navigator->SetGoal(g);
          },
          py::arg("goals"), "Sets the goal nodes (an int or a sequence) and starts a new episode (one search).")
      .def(
          "set_goal_text",
          [](PyNavigator& n, const std::string& text, const py::object& encoder, const py::object& exclude) {
            const ExclusiveUse::Hold hold(n.use, "Navigator.set_goal_text");
            const Matrix e = EncoderArg(encoder, "encoder")->Encode({text});
            CheckClipDim(*n.map, e.cols(), "encoder");
            PreparedEncoder prepared({text}, e);
            const std::vector<bool> ex = ExcludeArg(exclude, "exclude", n.map->NumNodes());
            py::gil_scoped_release release;
            std::shared_lock lock(ClipMutex());
            const NodeId goal = navigation::NodeOfText(*n.map, prepared, text, ex.empty() ? nullptr : &ex);
            n.navigator->SetGoal({goal});
            return goal.value;
          },
          py::arg("text"), py::arg("encoder"), py::kw_only(), py::arg("exclude") = py::none(),
          "Sets the goal to the node whose CLIP vector best matches `text` (navigation::NodeOfText; `encoder` a\n"
          "callable or robohop.TextEncoder, the map's CLIP vectors from the file or Map.set_clip; exclude:\n"
          "(N,) bool of nodes left out, e.g. flag_stuff's) and starts a new episode; returns the node.")
      .def("stop", [](PyNavigator& n) {
             const ExclusiveUse::Hold hold(n.use, "Navigator.stop");
             n.navigator->Stop();
           }, "Ends the episode: zero commands until set_goal.")
      .def_property_readonly(
          "goals",
          [](PyNavigator& n) {
            const ExclusiveUse::Hold hold(n.use, "Navigator.goals");
            std::vector<std::int64_t> v;
            for (NodeId g : n.navigator->goals()) v.push_back(g.value);
            return OwnedArray<std::int64_t>(std::move(v));
          },
          "(G,) int64: the goal nodes of this episode (empty before set_goal).")
      .def_property_readonly(
          "plan",
          [](PyNavigator& n) {
            const ExclusiveUse::Hold hold(n.use, "Navigator.plan");
            std::vector<std::int64_t> v;
            for (NodeId g : n.navigator->plan()) v.push_back(g.value);
            return OwnedArray<std::int64_t>(std::move(v));
          },
          "Discrete mode: the plan followed (empty before the robot localized).")
      .def(
          "step",
          [](PyNavigator& n, const py::object& image, bool rgb) {
            const ExclusiveUse::Hold hold(n.use, "Navigator.step");
            const cv::Mat bgr = ImageArg(image, "image", rgb);
            py::gil_scoped_release release;
            return n.navigator->Step(bgr);
          },
          py::arg("image"), py::kw_only(), py::arg("rgb") = false,
          "One frame: an (H, W, 3) uint8 image, BGR unless rgb=True, any size (resized to the map's),\n"
          "segmented and described as the map's frames were.")
      .def(
          "step",
          [](PyNavigator& n, const py::object& masks, const py::object& descriptors) {
            const ExclusiveUse::Hold hold(n.use, "Navigator.step");
            const py::array a = py::module_::import("numpy").attr("asarray")(masks);
            if (a.ndim() < 2) throw py::value_error("masks: expected (K, H, W) masks or an (H, W) label image");
            const cv::Size size(static_cast<int>(a.shape(a.ndim() - 1)), static_cast<int>(a.shape(a.ndim() - 2)));
            FrameObservation frame;
            frame.frame.width = size.width;
            frame.frame.height = size.height;
            frame.segments = MasksArg(a, "masks", size, size);
            frame.descriptors = DescriptorsArg(descriptors, "descriptors", static_cast<long>(frame.segments.size()));
            py::gil_scoped_release release;
            const navigation::Observation obs =
                navigation::MakeObservation(std::move(frame), n.nav->build_options().graph, n.nav->layers());
            return n.navigator->Step(obs);
          },
          py::arg("masks"), py::arg("descriptors"),
          "One frame already segmented and described by your models: masks (K, H, W) bool or an (H, W)\n"
          "label image, descriptors (K, D) float32 (l2-normalized here, aggregated over the frame's own\n"
          "Delaunay graph as the map's nodes were).");

  py::module_ s = m.def_submodule("sim", R"doc(
The navigation simulator: seeded indoor worlds (rooms, doors, textured
objects, stuff), a ray-cast renderer (RGB, instance ids, depth), a unicycle
with collisions and geodesic distances. World frame: metres, x right, y up,
yaw counter-clockwise from +x. Poses are (x, y, yaw) tuples.)doc");

  py::class_<PyFrame>(s, "Frame", "What the camera sees at a pose.")
      .def_property_readonly("bgr", [](const PyFrame& f) { return MatCopy(f.bgr); }, "(H, W, 3) uint8, BGR.")
      .def_property_readonly(
          "rgb",
          [](const PyFrame& f) {
            cv::Mat rgb;
            cv::cvtColor(f.bgr, rgb, cv::COLOR_BGR2RGB);
            return MatCopy(rgb);
          },
          "(H, W, 3) uint8, RGB.")
      .def_property_readonly("instance_ids", [](const PyFrame& f) { return MatCopy(f.ids); },
                             "(H, W) int32: the instance id seen at each pixel (1 floor, 2 ceiling, walls, objects).")
      .def_property_readonly("depth", [](const PyFrame& f) { return MatCopy(f.depth); },
                             "(H, W) float32: metres along the optical axis.");

  py::class_<simulation::GeodesicField>(s, "GeodesicField", "Geodesic distances (m) on the occupancy grid to a goal.")
      .def("at", [](const simulation::GeodesicField& g, double x, double y) { return g.At({x, y}); }, py::arg("x"), py::arg("y"),
           "Distance (m) from (x, y); inf where unreachable.")
      .def("__call__", [](const simulation::GeodesicField& g, const Pose& p) { return g.At({std::get<0>(p), std::get<1>(p)}); },
           py::arg("pose"), "Distance (m) from a pose (x, y, yaw).");

  s.def(
      "world_options", [] { return OptionDicts(WorldKeywords()); },
      "sim.World's keywords, as declared: dicts of name, aliases, field, type, default, range, unit, doc.");
  s.def(
      "robot_options", [] { return OptionDicts(RobotKeywords()); },
      "World.robot's keywords, as declared (simulation::SimRobotOptions): dicts as world_options().");
  py::class_<PyWorld>(s, "World", R"doc(
A generated indoor world with a camera and a robot.

    world = robohop.sim.World(seed=3)
    frame = world.render((x, y, yaw))          # .rgb, .bgr, .instance_ids, .depth
    pose, collided = world.step(pose, v, omega)  # one unicycle step of dt)doc")
      .def(py::init([](const py::object& seed, const py::kwargs& options) {
             simulation::SimWorldOptions o;
             SetField(o, "seed", seed, "seed");
             SetFromKwargs(o, options, "sim.World");
             CheckOptions(o.world, "invalid world option");
             CheckOptions(o.robot.camera, "invalid camera option");
             CheckOptions(o.robot.robot, "invalid robot option");
             auto w = std::make_unique<PyWorld>();
             w->camera = o.robot.camera;
             w->robot = o.robot.robot;
             w->bumper_recovery = o.robot.bumper_recovery;
             py::gil_scoped_release release;
             w->world = std::make_shared<simulation::World>(simulation::World::Generate(o.world));
             return w;
           }),
           py::arg("seed") = 1,
           ("World(seed=1, **options): the world's, its camera's, its unicycle's options and its robots'\n"
            "bumper_recovery as declared (simulation::SimWorldOptions; robohop.sim.world_options()):" +
            OptionsHelp(WorldKeywords()))
               .c_str())
      .def_property_readonly("seed", [](const PyWorld& w) { return w.world->options().seed; },
                             "The world's seed (same seed, same world).")
      .def_property_readonly("dt", [](const PyWorld& w) { return w.robot.dt; }, "Seconds per step.")
      .def_property_readonly("robot_radius", [](const PyWorld& w) { return w.robot.radius; },
                             "The robot's disc radius (m), for collisions and geodesics.")
      .def(
          "render",
          [](PyWorld& w, const Pose& pose) {
            const ObjectLock::Hold hold(w.lock, "World.render");
            PyFrame f;
            py::gil_scoped_release release;
            if (!w.renderer) w.renderer = std::make_unique<simulation::Renderer>(*w.world, w.camera);
            f = CopyFrame(w.renderer->Render(ToPose(pose)));
            return f;
          },
          py::arg("pose"), "Renders what the camera sees at pose (x, y, yaw): a sim.Frame.")
      .def(
          "step",
          [](const PyWorld& w, const Pose& pose, double v, double omega) {
            const simulation::StepResult r = simulation::StepUnicycle(*w.world, ToPose(pose), v, omega, w.robot);
            return py::make_tuple(FromPose(r.pose), r.collided);
          },
          py::arg("pose"), py::arg("v"), py::arg("omega"),
          "One unicycle step of dt with (v, omega) clamped: ((x, y, yaw), collided). A blocked translation\n"
          "stops at contact (collided True; the rotation is still applied). The bare unicycle: the robot\n"
          "eval navigation drives, with its bumper reflex, is World.robot(pose).")
      .def(
          "robot",
          [](const PyWorld& w, const Pose& pose, const py::kwargs& options) {
            simulation::SimRobotOptions o;
            o.camera = w.camera;
            o.robot = w.robot;
            o.bumper_recovery = w.bumper_recovery;
            SetFromKwargs(o, options, "World.robot");
            CheckOptions(o, "invalid simulated robot option");
            auto r = std::make_unique<PyRobot>();
            r->world = w.world;
            r->robot = std::make_unique<simulation::SimRobot>(*w.world, o, ToPose(pose));
            r->robot->Reset(ToPose(pose));  // raises robohop.Error naming a pose that is not free space
            return r;
          },
          py::arg("pose"),
          ("robot(pose, **options): the simulated robot at pose (x, y, yaw): a sim.Robot with this world's\n"
           "camera and unicycle and the bumper reflex (bumper_recovery=False: without it); the options as\n"
           "declared (simulation::SimRobotOptions; each defaults to the world's;\n"
           "robohop.sim.robot_options()):" +
           OptionsHelp(RobotKeywords()))
              .c_str())
      .def("is_free", [](const PyWorld& w, double x, double y) { return w.world->IsFree(x, y, w.robot.radius); },
           py::arg("x"), py::arg("y"), "Whether the robot's disc fits at (x, y).")
      .def("category_of", [](const PyWorld& w, int id) { return w.world->CategoryOf(id); }, py::arg("instance_id"),
           "The category of an instance id ('floor', 'wall', 'chair', ...).")
      .def_property_readonly("categories", [](const PyWorld& w) { return w.world->Categories(); },
                             "[(instance_id, category)] of every id > 0.")
      .def_property_readonly(
          "objects",
          [](const PyWorld& w) {
            py::list out;
            for (const simulation::SimObject& o : w.world->objects()) {
              py::dict d;
              d["instance_id"] = o.instance_id;
              d["category"] = o.category;
              d["center"] = py::make_tuple(o.center.x, o.center.y);
              d["half_extent"] = py::make_tuple(o.half_extent.x, o.half_extent.y);
              d["cylinder"] = o.cylinder;
              d["blocks_motion"] = o.blocks_motion;
              out.append(d);
            }
            return out;
          },
          "The objects: dicts of instance_id, category, center, half_extent, cylinder, blocks_motion.")
      .def(
          "teach_run",
          [](const PyWorld& w, int waypoints, double step_m) {
            simulation::TeachOptions o;
            o.waypoints = waypoints;
            o.step_m = step_m;
            o.robot_radius = w.robot.radius;
            CheckOptions(o, "invalid teach option");
            simulation::TeachRun run;
            {
              py::gil_scoped_release release;
              run = simulation::PlanTeachRun(*w.world, o);
            }
            py::array_t<double> poses({static_cast<py::ssize_t>(run.poses.size()), py::ssize_t{3}});
            double* p = poses.mutable_data();
            for (const simulation::Pose2D& q : run.poses) {
              *p++ = q.x;
              *p++ = q.y;
              *p++ = q.yaw;
            }
            py::dict d;
            d["poses"] = poses;
            d["path_m"] = OwnedArray<double>(std::vector<double>(run.path_m));
            return d;
          },
          py::arg("waypoints") = 4, py::arg("step_m") = 0.25,
          "A teach run through far-apart waypoints: {'poses': (T, 3) x, y, yaw, 'path_m': (T,) path length}.")
      .def(
          "geodesic_to_object",
          [](const PyWorld& w, int instance_id) {
            py::gil_scoped_release release;
            return simulation::GeodesicField::ToObject(*w.world, instance_id, w.robot.radius);
          },
          py::arg("instance_id"), "Geodesic field to an object (0 on free cells touching it).")
      .def(
          "geodesic_to_point",
          [](const PyWorld& w, double x, double y) {
            py::gil_scoped_release release;
            return simulation::GeodesicField::ToPoint(*w.world, {x, y}, w.robot.radius);
          },
          py::arg("x"), py::arg("y"), "Geodesic field to the point (x, y).")
      .def(
          "top_down",
          [](const PyWorld& w, const std::vector<std::vector<Pose>>& trajectories, double pixels_per_m,
             int goal_instance) {
            std::vector<std::vector<simulation::Pose2D>> t;
            for (const auto& traj : trajectories) {
              t.emplace_back();
              for (const Pose& p : traj) t.back().push_back(ToPose(p));
            }
            return MatCopy(simulation::DrawTopDown(*w.world, t, pixels_per_m, goal_instance));
          },
          py::arg("trajectories") = std::vector<std::vector<Pose>>{}, py::kw_only(), py::arg("pixels_per_m") = 40.0,
          py::arg("goal_instance") = 0, "(H, W, 3) uint8 BGR top view with trajectories drawn on it.");

  py::class_<PyRobot>(s, "Robot", R"doc(
The simulated robot (World.robot(pose)): the world's camera on its unicycle
base, through the bumper reflex (after a blocked step: turn 3 steps the way
the command turned, then 3 straight), one step of the world's dt per
command. The robot `eval navigation`, `navigate --sim` and the ROS
simulator node drive: the same commands from the same pose give the same
trajectory. One robot's state: not for concurrent use.

    robot = world.robot(tuple(world.teach_run()["poses"][0]))
    s = navigator.step(robot.render().bgr)
    if not s.final:
        pose, collided = robot.step(s.v, s.omega))doc")
      .def(
          "render",
          [](PyRobot& r) {
            const ExclusiveUse::Hold hold(r.use, "sim.Robot");
            PyFrame f;
            py::gil_scoped_release release;
            f = CopyFrame(r.robot->Render());
            return f;
          },
          "What the camera sees at the robot's pose: a sim.Frame.")
      .def(
          "step",
          [](PyRobot& r, double v, double omega) {
            const ExclusiveUse::Hold hold(r.use, "sim.Robot");
            const simulation::SimRobot::Motion& m = r.robot->Step(v, omega);
            return py::make_tuple(FromPose(m.pose), m.collided);
          },
          py::arg("v"), py::arg("omega"),
          "Drives one step of dt with (v, omega) through the bumper reflex: ((x, y, yaw), collided).\n"
          "Raises robohop.Error on a non-finite command (the robot does not move).")
      .def(
          "reset",
          [](PyRobot& r, const Pose& pose) {
            const ExclusiveUse::Hold hold(r.use, "sim.Robot");
            r.robot->Reset(ToPose(pose));
          },
          py::arg("pose"),
          "Moves the robot to pose and forgets any bumper recovery; raises robohop.Error naming a pose\n"
          "that is not free space.")
      .def_property_readonly("pose", [](const PyRobot& r) { return FromPose(r.robot->pose()); },
                             "(x, y, yaw) now.")
      .def_property_readonly("collided", [](const PyRobot& r) { return r.robot->collided(); },
                             "Whether the last step's translation was blocked.")
      .def_property_readonly(
          "command", [](const PyRobot& r) { return py::make_tuple(r.robot->last().v, r.robot->last().omega); },
          "The (v, omega) the last step applied: through the bumper reflex, clamped to the limits.")
      .def_property_readonly("steps", [](const PyRobot& r) { return r.robot->steps(); },
                             "Steps since the robot was made or reset.")
      .def_property_readonly("bumper_recovery", [](const PyRobot& r) { return r.robot->options().bumper_recovery; },
                             "Whether the bumper reflex is on.");

  // demo_sequence(frames, **options): the keywords of
  // simulation::DemoSequenceOptions as declared (seed, width, height,
  // objects; bind_options.h), help() from the declaration.
  static const std::string demo_doc =
      "The images of `robohop demo`'s synthetic sequence (BGR uint8), as its PNGs hold them; the\n"
      "options as `robohop demo` takes them (simulation::DemoSequenceOptions):" +
      OptionsHelp(PyOptions<simulation::DemoSequenceOptions>(Naming::kKeyword));
  s.def(
      "demo_sequence",
      [](const py::object& frames, const py::kwargs& options) {
        simulation::DemoSequenceOptions o;
        if (!frames.is_none()) SetField(o, "frames", frames, "frames");
        SetFromKwargs(o, options, "sim.demo_sequence");
        CheckOptions(o, "invalid demo option");
        std::vector<cv::Mat> images;
        {
          py::gil_scoped_release release;
          images = simulation::RenderDemoSequence(o);
        }
        py::list out;
        for (const cv::Mat& im : images) out.append(MatCopy(im));
        return out;
      },
      py::arg("frames") = py::none(), demo_doc.c_str());
}

}  // namespace robohop::python
