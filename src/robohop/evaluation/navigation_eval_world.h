// Internal to the navigation evaluation: one seed's world, teach run, maps
// (classical and ground truth) and goal choices, shared read-only by the
// episodes of that seed.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/navigation/navigator.h"
#include "robohop/navigation/observation.h"

namespace robohop::internal {

struct GoalChoice {
  int instance = 0;
  std::uint32_t frame = 0;
};

struct SeedWorld {
  std::uint32_t seed = 0;
  // The world the episodes run in (with a change, the changed one), its
  // teach run (the second session's) and the instance ids of its frames.
  simulation::World world;
  simulation::TeachRun teach;
  std::vector<cv::Mat> teach_ids;  // CV_32S instance ids per teach frame
  int gt_dim = 0;                  // one-hot size: largest instance id + 1
  // What the Navigators of each setting share (null when not prepared).
  std::shared_ptr<const navigation::NavigationMap> classical, ground_truth;
  // With a change (NavigationEvalOptions::change > 0): the world before it,
  // the first session's teach run in it and its frames' ids, its classical
  // map, and the merge of the first and second sessions (the first
  // session's node ids unchanged, the second's after them).
  simulation::World first_world;
  simulation::TeachRun first_teach;
  std::vector<cv::Mat> first_ids;
  std::shared_ptr<const navigation::NavigationMap> classical_first, classical_merged;
  sessions::MergeReport merge_report;
  std::vector<GoalChoice> goals;   // one per episode
  std::map<int, simulation::GeodesicField> fields;  // per goal instance
};

// Generates, renders and maps one seed (the settings that need a map).
std::unique_ptr<SeedWorld> PrepareSeed(std::uint32_t seed, const NavigationEvalOptions& options,
                                       bool classical, bool ground_truth);

// Ground-truth observation of an instance-id image: one segment per id
// covering at least min_area_fraction of the image, one-hot descriptors
// (h^0, used for the map's inter edges: exact associations), and as the
// rows matched ("aggregated") the one-hot joined with
// kGroundTruthContextWeight * its one-layer aggregation over the image's
// Delaunay graph, normalized: the same instance always scores above
// 1 / sqrt(1 + w^2) ~ 0.96 and another below w^2 / (1 + w^2) ~ 0.08, and
// among an instance's map nodes the one seen with the same neighbours wins
// (localization).
constexpr float kGroundTruthContextWeight = 0.3f;
Matrix WithContext(const Matrix& one_hot, const Matrix& context);
navigation::Observation GroundTruthObservation(const cv::Mat& ids, int dim, double min_area_fraction);

// Goal nodes: map nodes of frames [frame - 2, frame + 2] whose mask is at
// least half `instance` in the teach frame's instance image.
std::vector<NodeId> GoalNodes(const SeedWorld& w, const TopologicalMap& map, const GoalChoice& goal);
// The same for the frames of one session: `ids` its teach frames' instance
// images, its frame f being map frame first_frame + f.
std::vector<NodeId> GoalNodesOf(const std::vector<cv::Mat>& ids, const TopologicalMap& map, std::uint32_t first_frame,
                                const GoalChoice& goal);
// The goal's frame in the first session: of the frames showing the goal
// instance (as ChooseGoals wants it: >= 4 % of the image, near the centre;
// else the most of it anywhere), the one whose pose is nearest the second
// session's goal pose. None when the first session never saw it (a
// replacement).
std::optional<std::uint32_t> FirstSessionGoalFrame(const SeedWorld& w, const GoalChoice& goal,
                                                   const NavigationEvalOptions& options);
// The goal set an episode with `map` is given (GoalNodes in the map's
// sessions: the first's, the second's; for the merge the second's and
// those of the first's that a cross-session edge joins to one of them,
// the object seen at the same place: a moved object's old views are left
// out).
std::vector<NodeId> EpisodeGoalNodes(const SeedWorld& w, NavigationMapKind kind, const TopologicalMap& map,
                                     const GoalChoice& goal, const NavigationEvalOptions& options);

// The instance most of each node's mask covers in its frame's instance
// image (0: none), map frame first_frame + f being ids[f]. O(pixels of the
// masks).
std::vector<int> NodeInstances(const TopologicalMap& map, std::uint32_t first_frame, const std::vector<cv::Mat>& ids);
// With a change: the merged map's cross-session edges and stale marks
// checked against the instance images and the teach poses (the
// NavigationSeedMerge counts after `changes`).
void CheckMerge(const SeedWorld& w, const NavigationEvalOptions& options, NavigationSeedMerge* merge);

// Teach pose index an episode of `split` starts from: 3 m (easy) or 5 m
// (hard) of path before the goal frame, or 0 (full).
std::size_t StartIndex(const simulation::TeachRun& teach, std::uint32_t goal_frame, NavigationSplit split);

// Success, shortest, SPL and soft SPL of an episode from its start_distance,
// final_distance and path_length (the definitions in navigation_eval.h).
void ScoreEpisode(double success_distance, NavigationEpisode* ep);

// Runs one episode (a job of the suite).
NavigationEpisode RunEpisode(const SeedWorld& w, int episode, NavigationSetting setting,
                             navigation::ControllerMode mode, NavigationSplit split,
                             const NavigationEvalOptions& options,
                             NavigationMapKind map = NavigationMapKind::kTeach);

}  // namespace robohop::internal
