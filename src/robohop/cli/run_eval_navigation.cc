// robohop eval navigation and robohop eval yaw.
#include <algorithm>
#include <map>
#include <span>

#include <fmt/format.h>

#include "robohop/cli/flags.h"
#include "robohop/cli/navigation_commands.h"
#include "robohop/core/error.h"
#include "robohop/core/options_json.h"
#include "robohop/core/image_io.h"

namespace robohop::cli {

namespace {

Json PoseJson(const simulation::Pose2D& p) { return {{"x", p.x}, {"y", p.y}, {"yaw", p.yaw}}; }

// An enum list by its declared names (core/fields.h).
template <class E>
Json NamesJson(const std::vector<E>& values) {
  Json out = Json::array();
  for (const E v : values) out.push_back(fields::NameOf(v));
  return out;
}

// The navigation map's and the navigator's options, every declared field
// (core/options_json.h): layers, stuff_*, retriangulate, then "continuous",
// "discrete" and "navigator" objects; `suffix` is added to each key.
void AddNavigationOptions(Json& out, const navigation::NavigationMapOptions* map, const navigation::NavigatorOptions& navigator,
                          const std::string& suffix = "") {
  Json all = map ? fields::ToJson(*map) : Json::object();
  all.update(fields::ToJson(navigator));  // (a named object: items() of a temporary would dangle)
  for (const auto& [key, value] : all.items()) out[key + suffix] = value;
}

}  // namespace

EvalNavigationReport RunEvalNavigation(const EvalNavigationCommand& c) {
  if (c.combine.empty()) return {c.eval, EvaluateNavigation(c.eval), c.list_episodes};
  NavigationCombined joined = CombineNavigationShards(c.combine);
  joined.options.output_dir = c.eval.output_dir;  // the combine's own (a whole run's "output")
  if (!c.eval.output_dir.empty()) WriteNavigationEpisodesCsv(joined.result, c.eval.output_dir);
  return {joined.options, std::move(joined.result), c.list_episodes};
}

Json ResultJson(const EvalNavigationReport& report) {
  const NavigationEvalOptions& o = report.options;
  const NavigationEvalResult& r = report.result;
  Json out;
  out["success_rate"] = r.success_rate;
  out["spl"] = r.spl;
  out["soft_spl"] = r.soft_spl;
  out["seconds"] = r.seconds;
  out["seconds_per_step"] = r.seconds_per_step;
  Json summaries = Json::array();
  for (const NavigationSummary& s : r.summaries)
    summaries.push_back({{"setting", fields::NameOf(s.setting)}, {"mode", EpisodeModeName(s.mode)},
                         {"split", fields::NameOf(s.split)}, {"episodes", s.episodes},
                         {"success_rate", s.success_rate}, {"spl", s.spl}, {"soft_spl", s.soft_spl},
                         {"collisions", s.collisions}, {"steps", s.steps}, {"map", fields::NameOf(s.map)}});
  out["summaries"] = summaries;
  if (o.change > 0) {  // what merging each seed's two sessions gave
    Json merges = Json::array();
    for (const NavigationSeedMerge& m : r.merges) {
      Json changes = Json::array();
      for (const simulation::ObjectChange& ch : m.changes) {
        Json c = {{"kind", simulation::ObjectChangeName(ch.kind)}, {"instance_id", ch.instance_id}};
        if (ch.new_instance_id) c["new_instance_id"] = ch.new_instance_id;
        changes.push_back(std::move(c));
      }
      merges.push_back({{"seed", m.seed}, {"first_frames", m.first_frames}, {"second_frames", m.second_frames},
                        {"first_nodes", m.first_nodes}, {"second_nodes", m.second_nodes},
                        {"cross_session_edges", m.cross_session_edges}, {"stale_nodes", m.stale_nodes},
                        {"cross_session_edges_same_object", m.cross_session_edges_same_object},
                        {"cross_session_edges_far", m.cross_session_edges_far},
                        {"planning_cross_session_edges", m.planning_cross_session_edges},
                        {"planning_cross_session_edges_far", m.planning_cross_session_edges_far},
                        {"stale_nodes_changed", m.stale_nodes_changed}, {"changed_nodes", m.changed_nodes},
                        {"changes", std::move(changes)}});
    }
    out["merges"] = std::move(merges);
  }
  Json episodes = Json::array();
  for (const NavigationEpisode& e : r.episodes) {
    Json j = {{"seed", e.seed}, {"episode", e.episode}, {"setting", fields::NameOf(e.setting)},
              {"mode", EpisodeModeName(e.mode)}, {"split", fields::NameOf(e.split)}, {"map", fields::NameOf(e.map)}, {"goal_instance", e.goal_instance}, {"goal_category", e.goal_category},
              {"goal_frame", e.goal_frame}, {"goal_nodes", e.goal_nodes}, {"goal_node_ids", e.goal_node_ids},
              {"start", PoseJson(e.start)},
              {"end", PoseJson(e.end)}, {"start_distance", e.start_distance}, {"shortest", e.shortest},
              {"final_distance", e.final_distance}, {"path_length", e.path_length}, {"steps", e.steps},
              {"collisions", e.collisions}, {"success", e.success}, {"spl", e.spl},
              {"soft_spl", e.soft_spl}, {"final_state", e.final_state}};
    if (o.trace) {
      Json steps = Json::array();
      for (std::size_t i = 0; i < e.trace.size(); ++i) {
        const NavigationEpisode::Step& st = e.trace[i];
        const simulation::Pose2D& p = e.trajectory[std::min(i, e.trajectory.size() - 1)];
        steps.push_back({{"pose", PoseJson(p)}, {"distance_m", st.distance_m}, {"state", st.state},
                         {"target", st.target}, {"target_frame", st.target_frame}, {"plan_step", st.plan_step}, {"plan_size", st.plan_size},
                         {"area_ratio", st.area_ratio}, {"localized_frame", st.localized_frame},
                         {"matches", st.matches}, {"best_similarity", st.best_similarity}});
      }
      j["trace"] = std::move(steps);
    }
    episodes.push_back(std::move(j));
  }
  out["episodes"] = report.list_episodes ? episodes : Json::array();
  if (!r.shard.empty())  // a shard's run (its partial result file holds every episode in full)
    out["shard"] = {{"shard", r.shard}, {"episodes", r.episodes.size()}, {"grid_episodes", r.grid_episodes},
                    {"file", NavigationShardFileName(r.shard)}};
  Json seeds = Json::array();
  for (auto s : o.seeds) seeds.push_back(s);
  out["options"] = {{"seeds", seeds},
                    {"episodes", o.episodes},
                    {"modes", NamesJson(o.modes)},
                    {"splits", NamesJson(o.splits)},
                    {"settings", NamesJson(o.settings)},
                    {"max_steps", o.max_steps},
                    {"success_distance", o.success_distance},
                    {"change", o.change},
                    {"change_seed", o.change_seed},
                    {"change_maps", NamesJson(o.change_maps)},
                    {"threads", o.threads},
                    {"output", o.output_dir},
                    {"camera", {{"width", o.camera.width}, {"height", o.camera.height}, {"hfov_deg", o.camera.hfov_deg}}},
                    {"robot", {{"radius", o.robot.radius}, {"dt", o.robot.dt}, {"max_v", o.robot.max_v},
                               {"max_omega", o.robot.max_omega}}}};
  if (o.change > 0) out["options"]["merge"] = fields::ToJson(o.merge);  // how the sessions were merged
  AddNavigationOptions(out["options"], &o.navigation_map, o.navigator);
  AddNavigationOptions(out["options"], nullptr, o.navigator_ground_truth, "_ground_truth");
  return out;
}

std::string FormatEvalNavigation(const EvalNavigationReport& report) {
  const NavigationEvalResult& r = report.result;
  // With a change, a column for the map (first, second, merged).
  const bool maps = report.options.change > 0;
  const std::string map_head = maps ? fmt::format(" {:<6}", "map") : "";
  std::string s = fmt::format("{:<13} {:<10} {:<5}{} {:>4} {:>6} {:>6} {:>8} {:>10} {:>7}\n", "setting", "mode",
                              "split", map_head, "n", "SR", "SPL", "softSPL", "collisions", "steps");
  for (const NavigationSummary& g : r.summaries)
    s += fmt::format("{:<13} {:<10} {:<5}{} {:>4} {:>6.2f} {:>6.3f} {:>8.3f} {:>10.1f} {:>7.1f}\n",
                     fields::NameOf(g.setting), EpisodeModeName(g.mode), fields::NameOf(g.split),
                     maps ? fmt::format(" {:<6}", fields::NameOf(g.map)) : "", g.episodes, g.success_rate, g.spl,
                     g.soft_spl, g.collisions, g.steps);
  for (const NavigationSeedMerge& m : r.merges)
    s += fmt::format("seed {}: {} objects changed; first session {} frames, second {}; {} cross-session edges "
                     "({} on one object, {} between frames > 1.5 m apart; planning keeps {}, {} of them far), "
                     "{} stale nodes ({} on a changed object, of {} such nodes)\n",
                     m.seed, m.changes.size(), m.first_frames, m.second_frames, m.cross_session_edges,
                     m.cross_session_edges_same_object, m.cross_session_edges_far, m.planning_cross_session_edges,
                     m.planning_cross_session_edges_far, m.stale_nodes, m.stale_nodes_changed, m.changed_nodes);
  s += fmt::format("all: SR {:.3f}, SPL {:.3f}, soft SPL {:.3f} over {} episodes in {:.1f} s ({:.1f} ms/step)\n",
                   r.success_rate, r.spl, r.soft_spl, r.episodes.size(), r.seconds, 1e3 * r.seconds_per_step);
  if (!r.shard.empty())
    s += fmt::format("shard {}: {} of the grid's {} episodes; partial result {} (join with --combine)\n", r.shard,
                     r.episodes.size(), r.grid_episodes, NavigationShardFileName(r.shard));
  return s;
}

EvalYawReport RunEvalYaw(const EvalYawCommand& c) {
  const cv::Mat pano = ReadImage(c.panorama);
  return {c.panorama, c.eval, EvaluateYaw(pano, c.eval)};
}

Json ResultJson(const EvalYawReport& report) {
  const YawEvalResult& r = report.result;
  Json out;
  out["panorama"] = report.panorama;
  out["success_rate"] = r.success_rate;
  Json per_mode = Json::object();
  for (const auto& [mode, sr] : r.success_rate_per_mode) per_mode[fields::NameOf(mode)] = sr;
  out["success_rate_per_mode"] = per_mode;
  out["map"] = {{"frames", r.map_frames},
                {"nodes", r.map_nodes},
                {"edges", r.map_edges},
                {"largest_track", {{"nodes", r.largest_track.nodes}, {"frames", r.largest_track.frames}}}};
  Json trials = Json::array();
  for (const YawTrial& t : r.trials)
    trials.push_back({{"mode", fields::NameOf(t.mode)}, {"start_heading_deg", t.start_heading_deg},
                      {"final_heading_deg", t.final_heading_deg}, {"goal_frame", t.goal_frame},
                      {"goal_node", t.goal_node}, {"goal_lon_deg", t.goal_lon_deg}, {"steps", t.steps},
                      {"final_state", t.final_state}, {"final_offset_px", t.final_offset_px},
                      {"success", t.success}});
  if (report.options.trace) {
    for (std::size_t i = 0; i < r.trials.size(); ++i) {
      Json steps = Json::array();
      for (const YawTrial::Step& st : r.trials[i].trace)
        steps.push_back({{"heading_deg", st.heading_deg}, {"omega", st.omega}, {"state", st.state},
                         {"matches", st.matches}, {"false_matches", st.false_matches},
                         {"min_path_length", st.min_path_length}, {"goal_offset_px", st.goal_offset_px},
                         {"target_node", st.target_node}, {"localized_frame", st.localized_frame}});
      trials[i]["trace"] = std::move(steps);
    }
  }
  out["trials"] = trials;
  out["seconds"] = r.seconds;
  const YawEvalOptions& o = report.options;
  out["options"] = {{"frames", o.split.frames}, {"fov_deg", o.split.fov_deg}, {"width", o.split.width},
                    {"height", o.split.height}, {"trials", o.trials}, {"seed", o.seed}, {"modes", NamesJson(o.modes)},
                    {"max_steps", o.max_steps}, {"dt", o.dt}, {"tolerance", o.tolerance},
                    {"keypoints", fields::NameOf(o.build.keypoints.method)},
                    {"keypoint_model", fields::NameOf(o.build.keypoints.model)},
                    {"association", AssociationName(o.build.graph.association)}};
  AddNavigationOptions(out["options"], &o.navigation_map, o.navigator);
  return out;
}

namespace {

template <class S>
OptionGroup Infos(const std::string& group, const std::string& set_by, const S& defaults = S{}) {
  return {group, set_by, fields::Infos(defaults)};
}

}  // namespace

OptionsReport RunOptions() {
  return {{Infos<navigation::NavigationMapOptions>("navigation map",
                                                   "--NAME (kebab-case) on navigate, eval navigation, eval yaw"),
           Infos<navigation::NavigatorOptions>("controller",
                                               "--GROUP-NAME (kebab-case: --continuous-tau) or --controller "
                                               "NAME=VALUE on navigate, eval navigation, eval yaw")}};
}

Json ResultJson(const OptionsReport& r) {
  Json options = Json::array();
  for (const OptionGroup& g : r.groups)
    for (const fields::Info& i : g.options)
      options.push_back({{"name", i.name}, {"group", g.group}, {"set_by", g.set_by}, {"type", i.type},
                         {"default", i.default_value}, {"range", i.range}, {"unit", i.unit}, {"doc", i.doc}});
  return {{"options", options}};
}

std::string FormatOptions(const OptionsReport& r) {
  std::string s;
  for (const OptionGroup& g : r.groups) {
    if (g.options.empty()) continue;
    s += fmt::format("{}{} options ({}):\n", s.empty() ? "" : "\n", g.group, g.set_by);
    for (const fields::Info& o : g.options) {
      std::string range = o.range;
      if (!o.unit.empty()) range += (range.empty() ? "" : " ") + o.unit;
      s += fmt::format("  {:<36} {:>6} {:<8} {:<24} {}\n", o.name, o.default_value, o.type, range, o.doc);
    }
  }
  return s;
}

std::string FormatEvalYaw(const EvalYawReport& report) {
  const YawEvalResult& r = report.result;
  std::string s = fmt::format("{}: map of {} frames, {} nodes; largest segment track {} nodes over {} frames\n",
                              report.panorama, r.map_frames, r.map_nodes, r.largest_track.nodes,
                              r.largest_track.frames);
  // By mode name, as the JSON object's keys (a mode given twice once).
  std::map<std::string, double> per_mode;
  for (const auto& [mode, sr] : r.success_rate_per_mode) per_mode[fields::NameOf(mode)] = sr;
  for (const auto& [mode, sr] : per_mode) s += fmt::format("  {:<11} success {:.1f}%\n", mode, 100 * sr);
  s += fmt::format("  all         success {:.1f}% of {} trials ({:.1f} s)\n", 100 * r.success_rate, r.trials.size(),
                   r.seconds);
  return s;
}

}  // namespace robohop::cli

namespace robohop::cli {

namespace {

// The controller fields the ground-truth setting takes from the classical
// one (the rest keep its own defaults: its match thresholds).
constexpr const char* kBothSettings[] = {
    "continuous.tau",         "continuous.gain",           "continuous.submap_radius",
    "continuous.stall_steps", "discrete.lookahead",        "discrete.hop_area_ratio",
    "discrete.done_area_ratio", "navigator.done_at_closest_goal_view", "navigator.replan_lost_steps"};

std::string JoinNames(std::span<const char* const> names) {
  std::string out;
  for (const char* n : names) out += (out.empty() ? "" : ", ") + DerivedFlagName("", n);
  return out;
}

// The fields `names` of `to` set to `from`'s.
template <class S>
void CopyFields(const S& from, S& to, std::span<const char* const> names) {
  S source = from;
  fields::ForEachField(source, [&](const std::string& name, auto& value, const fields::Spec&) {
    if (std::find(names.begin(), names.end(), name) == names.end()) return;
    using T = std::remove_cvref_t<decltype(value)>;
    fields::ForEachField(to, [&](const std::string& n, auto& target, const fields::Spec&) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(target)>, T>)
        if (n == name) target = value;
    });
  });
}

}  // namespace

std::vector<NestedAction> AddEvalNavigationKinds(CLI::App& eval, bool& json) {
  auto c = std::make_shared<EvalNavigationCommand>();
  auto* n = eval.add_subcommand("navigation",
                                "Closed-loop navigation in the simulator: SR, SPL, soft SPL per setting, "
                                "mode and split");
  // --seeds (N, A-B or a comma list), --episodes, --modes (today's --mode;
  // both), --splits (--split; all), --settings (--setting; all),
  // --max-steps, --success-distance, --threads, --output-dir (and today's
  // --output), --trace (a switch), --random-turn-probability,
  // --bumper-recovery: NavigationEvalOptions::Describe.
  AddDeclaredFlags(*n, c->eval, {.switches = {"trace"}, .name_fields = true});
  n->add_option_function<std::string>(
       "--match-threshold",
       [c](const std::string& t) {
         for (const char* field : {"continuous.match_threshold", "discrete.match_threshold"})
           SetDeclaredField(c->eval.navigator, field, "--match-threshold", t);
       },
       "Classical: match similarity of both controllers (--continuous-match-threshold and "
       "--discrete-match-threshold)")
      ->type_name("FLOAT")
      ->default_str(fmt::format("{}", c->eval.navigator.continuous.match_threshold));
  // The classical setting's controller (the ground truth takes kBothSettings
  // from it, below); today's names of some fields kept beside the derived ones.
  AddNavigatorFlags(*n, c->eval.navigator,
                    {{"continuous.tau", "--tau"},
                     {"continuous.gain", "--gain"},
                     {"continuous.submap_radius", "--submap-radius"},
                     {"continuous.stall_steps", "--stall-steps"},
                     {"discrete.lookahead", "--lookahead"},
                     {"discrete.verify_frame_hops", "--verify-frame-hops"},
                     {"discrete.goal_align_min_matches", "--goal-align-min-matches"},
                     {"discrete.done_frame_hops", "--done-frame-hops"},
                     {"navigator.done_at_closest_goal_view", "--done-at-closest-goal-view"},
                     {"navigator.replan_lost_steps", "--replan-lost-steps"},
                     {"discrete.done_area_ratio", "--done-area-ratio"},
                     {"discrete.hop_area_ratio", "--hop-area-ratio"}});
  AddNavigationMapFlags(*n, c->eval.navigation_map);  // --layers, --stuff-*-fraction, --retriangulate
  // With --change, how the two sessions are merged (robohop merge's
  // --link-* and the --stale-* fields); the seeds run in parallel, so each
  // links on one thread.
  AddDeclaredFlags(*n, c->eval.merge, {.skip = {"require_connected", "link.threads"}});
  n->footer(std::string("The ground-truth setting takes these controller fields from the classical one (the flags "
                        "above): ") + JoinNames(kBothSettings) + "; --controller sets the classical setting's alone.");
  // The simulated robot, from its declarations: the camera's --width (also
  // the processing width), --height, --hfov-deg, --height-m, and the
  // unicycle's --robot-radius, --robot-dt, --robot-max-v, --robot-max-omega.
  AddDeclaredFlags(*n, c->eval.camera);
  AddDeclaredFlags(*n, c->eval.robot, {.prefix = "robot"});
  n->add_flag("!--no-episodes", c->list_episodes, "Leave the per-episode array out of the JSON");
  n->add_option("--combine", c->combine,
                "Join the partial results of a sharded run (--shard K/N): its navigation-shard-*.json files or "
                "folders of them; prints the whole run's table (--json, --no-episodes; --output-dir: "
                "episodes.csv) and takes no grid option")
      ->type_name("FILE_OR_DIR ...")
      ->expected(1, -1);

  auto y = std::make_shared<EvalYawCommand>();
  auto* w = eval.add_subcommand("yaw", "Pure rotation on a panorama: turn to bring a goal segment to the "
                                       "image centre");
  w->add_option("panorama", y->panorama, "Equirectangular panorama image")->required();
  // --trials, --seed, --max-steps, --dt, --tolerance, --trace (a switch),
  // --modes (today's --mode): YawEvalOptions::Describe.
  AddDeclaredFlags(*w, y->eval, {.switches = {"trace"}, .name_fields = true});
  // The mapping turn, PanoSplitOptions as declared (pano/pano.h): --frames
  // (at least 2: YawEvalOptions::IsValid), --fov-deg (today's --fov),
  // --width, --height, --pitch-deg, --first-yaw-deg.
  AddDeclaredFlags(*w, y->eval.split, {.name_fields = true});
  AddNavigatorFlags(*w, y->eval.navigator,  // today's names of some fields kept beside the derived ones
                    {{"discrete.verify_frame_hops", "--verify-frame-hops"},
                     {"discrete.goal_align_min_matches", "--goal-align-min-matches"},
                     {"continuous.goal_align_min_matches", "--goal-frame-align"},
                     {"continuous.goal_align_frame_hops", "--goal-frame-align-hops"},
                     {"continuous.goal_align_views", "--goal-frame-views"},
                     {"discrete.goal_align_views", "--goal-align-views"}});
  AddNavigationMapFlags(*w, y->eval.navigation_map);  // --layers, --stuff-*-fraction, --retriangulate
  AddKeypointFlags(*w, y->eval.build);  // the map's inter-image association (--keypoints, --association)

  NestedAction nav_action{n, [c, n, &json] {
                            if (!c->combine.empty())  // the options are the shards'
                              for (const CLI::Option* opt : n->get_options())
                                if (opt->count() > 0 && opt->get_name() != "--combine" &&
                                    opt->get_name() != "--json" && opt->get_name() != "--no-episodes" &&
                                    opt->get_name() != "--output-dir" && opt->get_name() != "--output")
                                  throw UsageError("--combine takes the shards' options; " + opt->get_name() +
                                                   " cannot be given with it");
                            CopyFields(c->eval.navigator, c->eval.navigator_ground_truth, kBothSettings);
                            return Emit(RunEvalNavigation(*c), json, FormatEvalNavigation);
                          }};
  NestedAction yaw_action{w, [y, &json] {
                            return Emit(RunEvalYaw(*y), json, FormatEvalYaw);
                          }};
  return {nav_action, yaw_action};
}

}  // namespace robohop::cli
