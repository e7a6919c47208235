// One closed-loop episode of the navigation suite.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>

#include "robohop/core/error.h"
#include "robohop/evaluation/navigation_eval_world.h"
#include "robohop/navigation/navigator.h"
#include "robohop/simulation/robot.h"

namespace robohop::internal {

namespace {

// What the episode's driver decides at a step.
struct Action {
  double v = 0, omega = 0;
  bool stop = false;
  std::string state;
};

// Drives the episode's robot (simulation::SimRobot: the camera, the unicycle and,
// with `bumper_recovery`, the reflex) from ep.start with
// `act(robot) -> {v, omega, stop, state}` until the success region, a stop
// or the step budget.
template <typename Act>
void Drive(const SeedWorld& w, const simulation::GeodesicField& field, const NavigationEvalOptions& o,
           bool bumper_recovery, NavigationEpisode& ep, Act&& act) {
  simulation::SimRobotOptions ro;
  ro.camera = o.camera;
  ro.robot = o.robot;
  ro.bumper_recovery = bumper_recovery;
  simulation::SimRobot robot(w.world, ro, ep.start);
  ep.trajectory.push_back(robot.pose());
  for (int step = 0; step < o.max_steps; ++step) {
    const simulation::Pose2D pose = robot.pose();
    if (field.At({pose.x, pose.y}) <= o.success_distance) break;
    const Action a = act(robot);
    ep.final_state = a.state;
    if (a.stop) break;
    const simulation::SimRobot::Motion& m = robot.Step(a.v, a.omega);
    ep.path_length += std::hypot(m.pose.x - pose.x, m.pose.y - pose.y);
    ep.collisions += m.collided;
    ep.steps = step + 1;
    ep.trajectory.push_back(m.pose);
  }
  ep.end = robot.pose();
  ep.final_distance = field.At({ep.end.x, ep.end.y});
}

}  // namespace

NavigationEpisode RunEpisode(const SeedWorld& w, int episode, NavigationSetting setting,
                             navigation::ControllerMode mode, NavigationSplit split,
                             const NavigationEvalOptions& o, NavigationMapKind map) {
  NavigationEpisode ep;
  ep.seed = w.seed;
  ep.episode = episode;
  ep.setting = setting;
  if (setting != NavigationSetting::kRandomWalk) ep.mode = mode;
  ep.split = split;
  ep.map = map;
  const GoalChoice& goal = w.goals[episode];
  ep.goal_instance = goal.instance;
  ep.goal_category = w.world.CategoryOf(goal.instance);
  ep.goal_frame = goal.frame;
  ep.start = w.teach.poses[StartIndex(w.teach, goal.frame, split)];
  const simulation::GeodesicField& field = w.fields.at(goal.instance);
  ep.start_distance = field.At({ep.start.x, ep.start.y});

  if (setting == NavigationSetting::kRandomWalk) {
    // (The seed adds the length of the split's name, as it always has.)
    std::mt19937 rng(w.seed * 31u + static_cast<std::uint32_t>(episode) * 1009u +
                     static_cast<std::uint32_t>(std::strlen(fields::NameOf(split))));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double omega = 0;
    int turning = 0;
    // The random walk has its own turn after a collision: no bumper reflex.
    Drive(w, field, o, false, ep, [&](const simulation::SimRobot& robot) {
      Action a;
      a.state = "random";
      if (robot.collided() && turning == 0) {
        turning = 2 + static_cast<int>(unit(rng) * 5);
        omega = (unit(rng) < 0.5 ? -1 : 1) * o.robot.max_omega;
      }
      if (turning > 0) {
        --turning;
        a.omega = omega;
        return a;
      }
      const bool fresh = unit(rng) < o.random_turn_probability;
      if (fresh) omega = (2 * unit(rng) - 1) * o.robot.max_omega;
      a.v = (o.random_turn_probability >= 1 ? unit(rng) : 1.0) * o.navigator.continuous.forward_speed;
      a.omega = omega;
      return a;
    });
  } else {
    const bool gt = setting == NavigationSetting::kGroundTruth;
    const std::shared_ptr<const navigation::NavigationMap>& m = gt                                 ? w.ground_truth
                                                                : map == NavigationMapKind::kFirst  ? w.classical_first
                                                                : map == NavigationMapKind::kMerged ? w.classical_merged
                                                                                                    : w.classical;
    Require(m != nullptr, std::string("navigation eval: no ") + fields::NameOf(map) + " map for seed " +
                              std::to_string(w.seed));
    const std::vector<NodeId> goals = EpisodeGoalNodes(w, map, m->map(), goal, o);
    ep.goal_nodes = goals.size();
    for (const NodeId n : goals) ep.goal_node_ids.push_back(n.value);
    if (goals.empty() && map == NavigationMapKind::kFirst) {
      // The first session never saw the goal object (it replaced another):
      // nothing to navigate to, a failure.
      ep.final_state = "no-goal-nodes";
      ep.end = ep.start;
      ep.trajectory = {ep.start};
      ep.final_distance = ep.start_distance;
      ScoreEpisode(o.success_distance, &ep);
      return ep;
    }
    Require(!goals.empty(), "navigation eval: no goal nodes for seed " + std::to_string(w.seed));
    navigation::NavigatorOptions options = gt ? o.navigator_ground_truth : o.navigator;
    options.mode = mode;
    navigation::Navigator navigator(m, options);
    navigator.SetGoal(goals, navigation::UnreachableGoal::kAccept);  // one search; unreachable: a failed episode
    Drive(w, field, o, o.bumper_recovery, ep, [&](simulation::SimRobot& robot) {
      const simulation::Pose2D pose = robot.pose();
      const simulation::RenderedFrame& f = robot.Render();
      const navigation::NavigationStep s =
          gt ? navigator.Step(GroundTruthObservation(f.instance_ids, w.gt_dim, o.build.segmenter.min_area_fraction))
             : navigator.Step(f.bgr);
      if (o.trace) {
        NavigationEpisode::Step st;
        st.distance_m = field.At({pose.x, pose.y});
        st.state = navigation::ControlStateName(s.command.state);
        st.v = s.command.v;
        st.omega = s.command.omega;
        if (s.command.target) {
          st.target = s.command.target->value;
          st.target_frame = m->map().nodes[s.command.target->value].frame.value;
        }
        st.plan_step = s.command.plan_step;
        st.plan_size = navigator.plan().size();
        st.area_ratio = s.command.area_ratio;
        if (s.command.localized_frame) st.localized_frame = s.command.localized_frame->value;
        st.matches = static_cast<int>(s.command.matches.size());
        if (!s.command.matches.empty()) st.best_similarity = s.command.matches.front().similarity;
        ep.trace.push_back(std::move(st));
      }
      Action a;
      a.v = s.command.v;
      a.omega = s.command.omega;
      a.state = navigation::ControlStateName(s.command.state);
      a.stop = s.Final();
      return a;
    });
  }
  ScoreEpisode(o.success_distance, &ep);
  return ep;
}

void ScoreEpisode(double success_distance, NavigationEpisode* e) {
  NavigationEpisode& ep = *e;
  ep.success = ep.final_distance <= success_distance;
  // Shortest: the geodesic path to the edge of the success region.
  const double shortest = std::max(0.0, ep.start_distance - success_distance);
  ep.shortest = shortest;
  const double efficiency = shortest > 0 ? shortest / std::max(shortest, ep.path_length) : 1.0;
  ep.spl = ep.success ? efficiency : 0.0;
  const double progress =
      ep.start_distance > 0 ? std::clamp(1.0 - ep.final_distance / ep.start_distance, 0.0, 1.0)
                            : (ep.success ? 1.0 : 0.0);
  ep.soft_spl = progress * efficiency;
}

}  // namespace robohop::internal
