// Closed-loop navigation in the simulator. For each seed
// a world is generated, its teach run rendered and mapped (the classical
// pipeline, or ground-truth segments and associations from the renderer's
// instance ids), and episodes are run: a goal object seen up close from a
// teach frame (its map nodes near that frame are the goal set), a start on
// the teach path 3 m (easy) or 5 m (hard) of path before that frame, or at
// the teach start (full), and the loop render -> segment/describe ->
// controller -> unicycle step for at most max_steps. Success: the robot is
// within success_distance (geodesic, m) of the goal object at some step (or
// where the controller said done). SPL = S * shortest / max(shortest,
// taken) with shortest the geodesic from the start to the success region
// (d_start - success_distance); soft SPL = (1 - d_final / d_start, clipped
// to [0, 1]) * shortest / max(shortest, taken). The random-walk setting drives random
// (v, omega) with a turn after each collision, on the same budget.
// Deterministic for any thread count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/navigation/navigator.h"
#include "robohop/sessions/merge.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop {

// What an episode perceives (its map and observations): the classical
// pipeline, ground-truth segments and associations, or no perception at
// all (the random walk). Names, once: "classical", "ground-truth",
// "random-walk" (the CLI's --setting, the JSON and CSV).
enum class NavigationSetting { kClassical, kGroundTruth, kRandomWalk };
inline constexpr fields::EnumName<NavigationSetting> kNavigationSettingNames[] = {
    {NavigationSetting::kClassical, "classical"},
    {NavigationSetting::kGroundTruth, "ground-truth"},
    {NavigationSetting::kRandomWalk, "random-walk"}};
constexpr std::span<const fields::EnumName<NavigationSetting>> EnumNames(NavigationSetting) {
  return kNavigationSettingNames;
}

// Where an episode starts: 3 m (easy) or 5 m (hard) of teach path before
// the goal frame, or at the teach start (full). Names "easy", "hard", "full".
enum class NavigationSplit { kEasy, kHard, kFull };
inline constexpr fields::EnumName<NavigationSplit> kNavigationSplitNames[] = {
    {NavigationSplit::kEasy, "easy"}, {NavigationSplit::kHard, "hard"}, {NavigationSplit::kFull, "full"}};
constexpr std::span<const fields::EnumName<NavigationSplit>> EnumNames(NavigationSplit) {
  return kNavigationSplitNames;
}

// The map an episode navigates with: the teach run's (no change), or, with
// NavigationEvalOptions::change, the first session's (taught in the world
// before the change), the second session's (taught in the changed world the
// episode runs in) or the merge of both (sessions::MergeMaps: linked, the
// first session's nodes the second does not re-observe marked stale).
// Names "teach", "first", "second", "merged".
enum class NavigationMapKind { kTeach, kFirst, kSecond, kMerged };
inline constexpr fields::EnumName<NavigationMapKind> kNavigationMapKindNames[] = {
    {NavigationMapKind::kTeach, "teach"},
    {NavigationMapKind::kFirst, "first"},
    {NavigationMapKind::kSecond, "second"},
    {NavigationMapKind::kMerged, "merged"}};
constexpr std::span<const fields::EnumName<NavigationMapKind>> EnumNames(NavigationMapKind) {
  return kNavigationMapKindNames;
}

// An episode's mode as reported: the controller mode's name, "random" for
// the random walk (no controller).
const char* EpisodeModeName(const std::optional<navigation::ControllerMode>& mode);

struct NavigationEvalOptions {
  std::vector<std::uint32_t> seeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  int episodes = 10;  // per seed, [1, 10000]
  std::vector<navigation::ControllerMode> modes = {navigation::ControllerMode::kContinuous,
                                                   navigation::ControllerMode::kDiscrete};
  std::vector<NavigationSplit> splits = {NavigationSplit::kEasy, NavigationSplit::kHard, NavigationSplit::kFull};
  std::vector<NavigationSetting> settings = {NavigationSetting::kClassical, NavigationSetting::kGroundTruth,
                                             NavigationSetting::kRandomWalk};
  int max_steps = 500;            // [1, 1e6]
  double success_distance = 1.0;  // m, > 0
  int threads = 0;                // 0: hardware threads
  std::string output_dir;         // per-episode JSON/CSV and failure figures ("" = none)
  bool trace = false;             // keep every step of every episode (NavigationEpisode::trace)
  // Change (issue 26): each episode runs in the world after this fraction
  // of its objects changed (simulation::WorldOptions::change, seeded by
  // change_seed), with three maps (NavigationMapKind): the first session,
  // taught before the change, the second, taught after it along the same
  // route, and their merge. 0: the world unchanged, one map. [0, 1]; the
  // classical setting only.
  double change = 0;
  std::uint32_t change_seed = 1;
  // ... and of those three maps, the ones to run (each episode once per map
  // listed, in the declared order first, second, merged; "teach" is
  // refused): an ablation of the merge reruns the merged map alone. The
  // merge is built only when it is listed.
  std::vector<NavigationMapKind> change_maps = {NavigationMapKind::kFirst, NavigationMapKind::kSecond,
                                                NavigationMapKind::kMerged};
  // Sharding (issue 27): "K/N" runs shard K of N of the episode grid, "auto/N"
  // takes K from $SLURM_ARRAY_TASK_ID, else $JOB_COMPLETION_INDEX
  // (mapping/shards.h ParseShardSpec); "" runs it all. See
  // NavigationGridOrder and WriteNavigationShard below.
  std::string shard;

  simulation::WorldOptions world;    // seed replaced by each of `seeds`
  simulation::CameraOptions camera;  // 320 x 240, 120 deg by default
  simulation::RobotOptions robot;
  simulation::TeachOptions teach;
  MapBuildOptions build;      // classical setting (processing width = camera width)
  // With a change: how the two sessions are merged (linked, stale marks).
  sessions::MergeOptions merge;
  // Classical: aggregation layers of map and observations, and the stuff
  // (nodes larger/wider than these image fractions) left out of path
  // lengths and plans; ground truth isolates its floor and ceiling
  // instances instead.
  navigation::NavigationMapOptions navigation_map;
  // Random walk: each step draws a new omega in [-max, max] with this
  // probability (1 = a fresh random (v, omega) every step, v in [0, speed]).
  double random_turn_probability = 1.0;
  // Bumper reflex in the loop, not in the controllers (simulation::SimRobot's
  // simulation::BumperReflex: after a blocked translation, turn in place 3 steps
  // the way the controller was turning and drive straight 3 steps). Not in
  // the random walk, which turns after a collision on its own.
  bool bumper_recovery = true;
  // The Navigator's controllers (its mode is set per job): the classical
  // setting, and the ground-truth one (one-hot instance descriptors).
  navigation::NavigatorOptions navigator;
  navigation::NavigatorOptions navigator_ground_truth;

  NavigationEvalOptions();
  // The fields, once (core/fields.h); eval navigation's --seeds (N, A-B or
  // a comma list), --episodes, --modes (today's --mode; both = every mode),
  // --splits (--split; all), --settings (--setting; all), --max-steps,
  // --success-distance, --threads, --output-dir (today's --output), --trace
  // (a switch), --random-turn-probability and --bumper-recovery derive from
  // it. Not listed: the nested options, which eval navigation derives on
  // their own (AddNavigatorFlags, AddNavigationMapFlags, the camera's and
  // the robot's AddDeclaredFlags) or sets itself (world, teach, build,
  // navigator_ground_truth).
  template <class V>
  void Describe(V& v) {
    using fields::Above, fields::In;
    v(seeds, {.name = "seeds", .doc = "world seeds: N, A-B or a comma list", .spans = true});
    v(episodes, {.name = "episodes", .range = In(1, 10000), .doc = "episodes (goal objects) per seed"});
    v(modes, {.name = "modes", .doc = "controllers (both: each)", .alias = "mode", .every = "both"});
    v(splits, {.name = "splits", .doc = "starts: easy (3 m), hard (5 m), full (teach start) or all", .alias = "split",
               .every = "all"});
    v(settings, {.name = "settings", .doc = "perception: classical, ground-truth, random-walk or all",
                 .alias = "setting", .every = "all"});
    v(max_steps, {.name = "max_steps", .range = In(1, 1000000), .unit = "steps", .doc = "step budget per episode"});
    v(success_distance, {.name = "success_distance", .range = Above(0), .unit = "m",
                         .doc = "success radius around the goal object"});
    v(threads, {.name = "threads", .range = In(0, 1024), .doc = "worker threads (0: all hardware threads)"});
    v(output_dir, {.name = "output_dir", .doc = "write episodes.csv, episodes.json and failures/*.png here",
                   .alias = "output"});
    v(trace, {.name = "trace",
              .doc = "JSON: every step of every episode (distance to the goal, state, plan node, area ratio, "
                     "matches)"});
    v(random_turn_probability, {.name = "random_turn_probability", .range = In(0, 1),
                                .doc = "random walk: the probability of a new random turn each step"});
    v(bumper_recovery, {.name = "bumper_recovery",
                        .doc = "after a blocked translation, turn in place 3 steps and drive straight 3 steps"});
    v(change, {.name = "change", .range = In(0, 1), .unit = "of the objects",
               .doc = "episodes in the world after this fraction of its objects changed, with the first "
                      "session's, the second session's and the merged map (0: unchanged, one map)"});
    v(change_seed, {.name = "change_seed", .doc = "which objects change, and how (with change > 0)"});
    v(change_maps, {.name = "change_maps",
                    .doc = "with change > 0: the maps each episode runs with (first, second, merged; a subset for "
                           "ablations)"});
    v(shard, {.name = "shard",
              .doc = "K/N: run shard K (0-based) of N of the episode grid and write its partial result to "
                     "--output-dir (auto/N: K from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX); --combine joins "
                     "them"});
  }
  // The declared ranges (each mode, split and setting a declared name;
  // threads in [0, 1024]), then: seeds, modes, splits and settings not
  // empty; the nested options valid.
  bool IsValid(std::string* error) const;
  // Whether change_maps lists `kind` (the maps a change runs with).
  bool RunsChangeMap(NavigationMapKind kind) const {
    return std::find(change_maps.begin(), change_maps.end(), kind) != change_maps.end();
  }
};

struct NavigationEpisode {
  std::uint32_t seed = 0;
  int episode = 0;
  NavigationSetting setting = NavigationSetting::kClassical;
  std::optional<navigation::ControllerMode> mode;  // none for the random walk (EpisodeModeName: "random")
  NavigationSplit split = NavigationSplit::kEasy;
  NavigationMapKind map = NavigationMapKind::kTeach;
  int goal_instance = 0;
  std::string goal_category;
  std::uint32_t goal_frame = 0;
  std::size_t goal_nodes = 0;
  // The goal set given to the Navigator (map node ids; empty when the map
  // never saw the goal object, e.g. a first session's after it was
  // replaced: a failed episode that does not drive).
  std::vector<std::uint32_t> goal_node_ids;
  simulation::Pose2D start, end;
  double start_distance = 0;  // geodesic to the goal object (m)
  double shortest = 0;        // start_distance - success_distance (to the success region)
  double final_distance = 0;
  double path_length = 0;     // taken (m)
  int steps = 0;
  int collisions = 0;
  bool success = false;
  double spl = 0, soft_spl = 0;
  std::string final_state;    // controller state at the end ("" random walk)
  std::vector<simulation::Pose2D> trajectory;
  // With NavigationEvalOptions::trace, one entry per command (not the random
  // walk): what the controller saw and decided at trajectory[i].
  struct Step {
    double distance_m = 0;            // geodesic to the goal object
    std::string state;                // the command's ControlState
    double v = 0, omega = 0;          // the controller's command (before the bumper reflex)
    std::int64_t target = -1;         // discrete: the plan node tracked (-1 none)
    std::int64_t target_frame = -1;   // discrete: that node's map frame
    std::size_t plan_step = 0;        // discrete: its index in the plan
    std::size_t plan_size = 0;        // discrete: the plan's length (0 before it exists)
    double area_ratio = 0;            // discrete: tracked / reference area
    std::int64_t localized_frame = -1;  // continuous: the voted map frame
    int matches = 0;                  // matches the command rests on
    float best_similarity = 0;        // of the first match
  };
  std::vector<Step> trace;
};

struct NavigationSummary {
  NavigationSetting setting = NavigationSetting::kClassical;
  std::optional<navigation::ControllerMode> mode;  // none for the random walk
  NavigationSplit split = NavigationSplit::kEasy;
  NavigationMapKind map = NavigationMapKind::kTeach;
  int episodes = 0;
  double success_rate = 0, spl = 0, soft_spl = 0;
  double collisions = 0, steps = 0;  // means per episode
};

// With a change, what merging one seed's two sessions gave.
struct NavigationSeedMerge {
  std::uint32_t seed = 0;
  std::size_t first_frames = 0, second_frames = 0;
  std::size_t first_nodes = 0, second_nodes = 0;
  std::size_t cross_session_edges = 0;
  std::size_t stale_nodes = 0;  // first-session nodes marked stale
  std::vector<simulation::ObjectChange> changes;  // what the change did to the world
  // Checked against the simulator's instance images (a node's object: the
  // instance most of its mask covers in its frame) and the teach poses:
  // cross-session edges joining one object (kept or moved) seen in both
  // sessions, of cross_session_edges;
  std::size_t cross_session_edges_same_object = 0;
  // cross-session edges between frames whose teach poses lie more than
  // 1.5 m apart (another place: a false link, or a moved object's);
  std::size_t cross_session_edges_far = 0;
  // the cross-session edges the planning graph keeps (navigation_map's
  // cross_session_* filters), and of those, between frames > 1.5 m apart;
  std::size_t planning_cross_session_edges = 0;
  std::size_t planning_cross_session_edges_far = 0;
  // stale nodes on an object the change moved, removed or replaced, of
  // stale_nodes; and the first session's nodes on such objects that are not
  // stuff (navigation_map.stuff_area_fraction): what a perfect marking would mark.
  std::size_t stale_nodes_changed = 0;
  std::size_t changed_nodes = 0;
};

struct NavigationEvalResult {
  std::vector<NavigationEpisode> episodes;
  std::vector<NavigationSeedMerge> merges;  // one per seed with a change, else empty
  std::vector<NavigationSummary> summaries;  // setting x mode x split x map
  double success_rate = 0, spl = 0, soft_spl = 0;  // over all episodes
  double seconds = 0;
  double seconds_per_step = 0;  // wall time / steps of all episodes
  // A shard's run (NavigationEvalOptions::shard): which shard, the episodes
  // of the whole grid, and each of `episodes`' index among them (the single
  // run's order). Empty for a whole run.
  std::string shard;             // "K/N"
  std::size_t grid_episodes = 0;
  std::vector<std::size_t> grid_indices;
};

// Throws robohop::Error on invalid options or an output folder that cannot
// be written.
NavigationEvalResult EvaluateNavigation(const NavigationEvalOptions& options);

// "1-10", "1,3,5-7" -> seeds; throws robohop::Error naming the item.
std::vector<std::uint32_t> ParseSeedList(const std::string& text);

// Fills r->summaries (setting x mode x split x map, in the order their first
// episode comes) and the totals over r->episodes; seconds_per_step from
// r->seconds. EvaluateNavigation's, and the combined shards'.
void SummarizeNavigation(NavigationEvalResult* r);

// Sharded evaluation (issue 27). The grid's episodes, in the single run's
// order (setting, mode, split, seed, map, episode: the JSON's "episodes"),
// are also listed seed first (seed, then the single run's order within it);
// shard K of N runs the contiguous range [K*J/N, (K+1)*J/N) of that list
// (J episodes), so a shard prepares few seed worlds (each seed's teach run
// and maps, as the whole run prepares them). NavigationGridOrder gives, for
// each position of the seed-first list, the episode's index in the single
// run's order.
std::vector<std::size_t> NavigationGridOrder(const NavigationEvalOptions& options);

// A shard's partial result file in `dir`: "navigation-shard-KKKKK-of-NNNNN.json"
// (K, N of result.shard), written atomically: the options (every declared
// field of the run and its nested groups), the shard, the grid size, and each
// episode in full with its grid index. Returns its path. Throws
// robohop::Error naming the file when it cannot be written.
std::string WriteNavigationShard(const NavigationEvalOptions& options, const NavigationEvalResult& result,
                                 const std::string& dir);
// "navigation-shard-00003-of-00007.json" for "3/7".
std::string NavigationShardFileName(const std::string& shard);
// `output_dir`/episodes.csv of `result` (what a whole run with output_dir
// writes beside its failure figures): for the combined shards.
void WriteNavigationEpisodesCsv(const NavigationEvalResult& result, const std::string& output_dir);

// The shards of one run joined: the options and the result a single
// EvaluateNavigation of the whole grid gives (episodes in its order,
// summaries and totals computed from them as it does; seconds the shards'
// sum, seconds_per_step from it). `paths`: shard files, or folders whose
// navigation-shard-*.json files are read. Throws robohop::Error naming the
// file: not a shard file, unreadable, a shard of another run (the first
// option that differs, beside threads and output_dir), a shard given twice,
// or, naming them, the shards missing of N.
struct NavigationCombined {
  NavigationEvalOptions options;  // the run's (shard cleared; threads and output_dir the first file's)
  NavigationEvalResult result;
  std::vector<std::string> files;  // the shard files read, in shard order
};
NavigationCombined CombineNavigationShards(const std::vector<std::string>& paths);

}  // namespace robohop
