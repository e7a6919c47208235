// Sharded navigation evaluation (issue 27): a shard's partial result file
// and the join of a run's shards into the whole run's result.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "robohop/core/atomic_file.h"
#include "robohop/core/error.h"
#include "robohop/core/options_json.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/mapping/shards.h"

namespace robohop {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kFormat = "robohop-eval-navigation-shard";
constexpr int kVersion = 1;
constexpr const char* kPrefix = "navigation-shard-";

// Every declared field of the run: its own and each nested group's.
Json OptionsJson(const NavigationEvalOptions& o) {
  Json j = fields::ToJson(o);
  j["world"] = fields::ToJson(o.world);
  j["camera"] = fields::ToJson(o.camera);
  j["robot"] = fields::ToJson(o.robot);
  j["teach"] = fields::ToJson(o.teach);
  j["build"] = fields::ToJson(o.build);
  j["merge"] = fields::ToJson(o.merge);
  j["navigation_map"] = fields::ToJson(o.navigation_map);
  j["navigator"] = fields::ToJson(o.navigator);
  j["navigator_ground_truth"] = fields::ToJson(o.navigator_ground_truth);
  return j;
}

NavigationEvalOptions OptionsFromJson(const Json& j, const std::string& what) {
  NavigationEvalOptions o;
  Json own = j;
  for (const char* group : {"world", "camera", "robot", "teach", "build", "merge", "navigation_map", "navigator",
                            "navigator_ground_truth"})
    own.erase(group);
  fields::FromJson(own, o, what + ": options");
  auto group = [&](const char* name, auto& nested) {
    Require(j.contains(name), what + ": options." + name + " missing");
    fields::FromJson(j.at(name), nested, what + ": options." + name);
  };
  group("world", o.world);
  group("camera", o.camera);
  group("robot", o.robot);
  group("teach", o.teach);
  group("build", o.build);
  group("merge", o.merge);
  group("navigation_map", o.navigation_map);
  group("navigator", o.navigator);
  group("navigator_ground_truth", o.navigator_ground_truth);
  return o;
}

// The options that make two shards one run: all but where and how fast each
// ran, and which shard it was.
Json RunIdentity(Json options) {
  for (const char* k : {"threads", "output_dir", "shard"}) options.erase(k);
  return options;
}

Json PoseJson(const simulation::Pose2D& p) { return Json::array({p.x, p.y, p.yaw}); }
simulation::Pose2D PoseOf(const Json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

Json EpisodeJson(const NavigationEpisode& e) {
  Json trajectory = Json::array();
  for (const simulation::Pose2D& p : e.trajectory) trajectory.push_back(PoseJson(p));
  Json trace = Json::array();
  for (const NavigationEpisode::Step& s : e.trace)
    trace.push_back({s.distance_m, s.state, s.v, s.omega, s.target, s.target_frame, s.plan_step, s.plan_size,
                     s.area_ratio, s.localized_frame, s.matches, s.best_similarity});
  return {{"seed", e.seed},
          {"episode", e.episode},
          {"setting", fields::NameOf(e.setting)},
          {"mode", e.mode ? Json(fields::NameOf(*e.mode)) : Json(nullptr)},
          {"split", fields::NameOf(e.split)},
          {"map", fields::NameOf(e.map)},
          {"goal_instance", e.goal_instance},
          {"goal_category", e.goal_category},
          {"goal_frame", e.goal_frame},
          {"goal_nodes", e.goal_nodes},
          {"goal_node_ids", e.goal_node_ids},
          {"start", PoseJson(e.start)},
          {"end", PoseJson(e.end)},
          {"start_distance", e.start_distance},
          {"shortest", e.shortest},
          {"final_distance", e.final_distance},
          {"path_length", e.path_length},
          {"steps", e.steps},
          {"collisions", e.collisions},
          {"success", e.success},
          {"spl", e.spl},
          {"soft_spl", e.soft_spl},
          {"final_state", e.final_state},
          {"trajectory", std::move(trajectory)},
          {"trace", std::move(trace)}};
}

NavigationEpisode EpisodeOf(const Json& j) {
  NavigationEpisode e;
  e.seed = j.at("seed").get<std::uint32_t>();
  e.episode = j.at("episode").get<int>();
  e.setting = fields::ParseEnum<NavigationSetting>(j.at("setting").get<std::string>(), "setting");
  if (!j.at("mode").is_null())
    e.mode = fields::ParseEnum<navigation::ControllerMode>(j.at("mode").get<std::string>(), "mode");
  e.split = fields::ParseEnum<NavigationSplit>(j.at("split").get<std::string>(), "split");
  e.map = fields::ParseEnum<NavigationMapKind>(j.at("map").get<std::string>(), "map");
  e.goal_instance = j.at("goal_instance").get<int>();
  e.goal_category = j.at("goal_category").get<std::string>();
  e.goal_frame = j.at("goal_frame").get<std::uint32_t>();
  e.goal_nodes = j.at("goal_nodes").get<std::size_t>();
  e.goal_node_ids = j.at("goal_node_ids").get<std::vector<std::uint32_t>>();
  e.start = PoseOf(j.at("start"));
  e.end = PoseOf(j.at("end"));
  e.start_distance = j.at("start_distance").get<double>();
  e.shortest = j.at("shortest").get<double>();
  e.final_distance = j.at("final_distance").get<double>();
  e.path_length = j.at("path_length").get<double>();
  e.steps = j.at("steps").get<int>();
  e.collisions = j.at("collisions").get<int>();
  e.success = j.at("success").get<bool>();
  e.spl = j.at("spl").get<double>();
  e.soft_spl = j.at("soft_spl").get<double>();
  e.final_state = j.at("final_state").get<std::string>();
  for (const Json& p : j.at("trajectory")) e.trajectory.push_back(PoseOf(p));
  for (const Json& s : j.at("trace")) {
    NavigationEpisode::Step st;
    st.distance_m = s.at(0).get<double>();
    st.state = s.at(1).get<std::string>();
    st.v = s.at(2).get<double>();
    st.omega = s.at(3).get<double>();
    st.target = s.at(4).get<std::int64_t>();
    st.target_frame = s.at(5).get<std::int64_t>();
    st.plan_step = s.at(6).get<std::size_t>();
    st.plan_size = s.at(7).get<std::size_t>();
    st.area_ratio = s.at(8).get<double>();
    st.localized_frame = s.at(9).get<std::int64_t>();
    st.matches = s.at(10).get<int>();
    st.best_similarity = s.at(11).get<float>();
    e.trace.push_back(std::move(st));
  }
  return e;
}

struct ShardFile {
  std::string path;
  ShardSpec spec;
  std::size_t grid_episodes = 0;
  Json options;
  double seconds = 0;
  std::vector<std::size_t> grid_indices;
  std::vector<NavigationEpisode> episodes;
};

ShardFile ReadShardFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  Require(static_cast<bool>(in), path + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  Json j;
  try {
    j = Json::parse(text.str());
  } catch (const std::exception& e) {
    throw Error(path + ": not a navigation shard file (not JSON: " + e.what() + ")");
  }
  Require(j.is_object() && j.value("format", "") == kFormat,
          path + ": not a navigation shard file (no \"format\": \"" + kFormat + "\")");
  Require(j.value("version", 0) == kVersion,
          fmt::format("{}: shard file version {} (this robohop reads {})", path, j.value("version", 0), kVersion));
  ShardFile f;
  f.path = path;
  try {
    f.spec = ParseShardSpec(j.at("shard").get<std::string>(), path + ": shard");
    f.grid_episodes = j.at("grid_episodes").get<std::size_t>();
    f.options = j.at("options");
    f.seconds = j.at("seconds").get<double>();
    f.grid_indices = j.at("grid_indices").get<std::vector<std::size_t>>();
    for (const Json& e : j.at("episodes")) f.episodes.push_back(EpisodeOf(e));
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path + ": malformed navigation shard file: " + e.what());
  }
  Require(f.grid_indices.size() == f.episodes.size(),
          fmt::format("{}: {} grid indices for {} episodes", path, f.grid_indices.size(), f.episodes.size()));
  return f;
}

// The first key (dotted) whose value differs, with both values.
std::string FirstDifference(const Json& a, const Json& b, const std::string& prefix = "") {
  for (const auto& [key, value] : a.items()) {
    const auto it = b.find(key);
    if (it == b.end()) return prefix + key + " (missing in one)";
    if (value.is_object() && it->is_object()) {
      const std::string d = FirstDifference(value, *it, prefix + key + ".");
      if (!d.empty()) return d;
    } else if (value != *it) {
      return prefix + key + " " + value.dump() + " vs " + it->dump();
    }
  }
  for (const auto& [key, value] : b.items())
    if (!a.contains(key)) return prefix + key + " (missing in one)";
  return "";
}

}  // namespace

std::string NavigationShardFileName(const std::string& shard) {
  const ShardSpec spec = ParseShardSpec(shard, "shard");
  return fmt::format("{}{:05d}-of-{:05d}.json", kPrefix, spec.index, spec.count);
}

std::string WriteNavigationShard(const NavigationEvalOptions& options, const NavigationEvalResult& r,
                                 const std::string& dir) {
  Require(!r.shard.empty(), "WriteNavigationShard: not a shard's result");
  Require(r.grid_indices.size() == r.episodes.size(), "WriteNavigationShard: an index per episode expected");
  NavigationEvalOptions o = options;
  o.shard = r.shard;  // auto/N resolved
  Json episodes = Json::array();
  for (const NavigationEpisode& e : r.episodes) episodes.push_back(EpisodeJson(e));
  const Json j = {{"format", kFormat},
                  {"version", kVersion},
                  {"shard", r.shard},
                  {"grid_episodes", r.grid_episodes},
                  {"grid_indices", r.grid_indices},
                  {"seconds", r.seconds},
                  {"options", OptionsJson(o)},
                  {"episodes", std::move(episodes)}};
  std::error_code ec;
  fs::create_directories(dir, ec);
  Require(!ec, "--output-dir: cannot create " + dir + ": " + ec.message());
  const std::string path = (fs::path(dir) / NavigationShardFileName(r.shard)).string();
  AtomicFile out(path);
  out.Write(j.dump() + "\n");
  out.Commit();
  return path;
}

NavigationCombined CombineNavigationShards(const std::vector<std::string>& paths) {
  Require(!paths.empty(), "--combine: no shard files or folders given");
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::directory_iterator(p, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(kPrefix, 0) == 0 && entry.path().extension() == ".json") found.push_back(entry.path().string());
      }
      Require(!ec, "--combine: cannot list " + p + ": " + ec.message());
      Require(!found.empty(), "--combine: " + p + " holds no " + kPrefix + "*.json file");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else {
      Require(fs::exists(p, ec), "--combine: " + p + " does not exist");
      files.push_back(p);
    }
  }
  std::vector<ShardFile> shards;
  for (const std::string& f : files) shards.push_back(ReadShardFile(f));
  const ShardFile& first = shards.front();
  const Json identity = RunIdentity(first.options);
  std::map<std::uint32_t, const ShardFile*> by_index;
  for (const ShardFile& s : shards) {
    Require(s.spec.count == first.spec.count,
            fmt::format("--combine: {} is shard {} of {}, {} of {}: not one run", s.path, s.spec.index,
                        s.spec.count, first.path, first.spec.count));
    const std::string d = FirstDifference(identity, RunIdentity(s.options));
    Require(d.empty(), "--combine: " + s.path + " is a shard of another run than " + first.path + ": options." + d);
    Require(s.grid_episodes == first.grid_episodes,
            fmt::format("--combine: {} has a grid of {} episodes, {} of {}", s.path, s.grid_episodes, first.path,
                        first.grid_episodes));
    const auto [it, fresh] = by_index.emplace(s.spec.index, &s);
    Require(fresh, fmt::format("--combine: shard {} of {} given twice: {} and {}", s.spec.index, s.spec.count,
                               it->second->path, s.path));
  }
  std::vector<std::string> missing;
  for (std::uint32_t k = 0; k < first.spec.count; ++k)
    if (!by_index.count(k)) missing.push_back(NavigationShardFileName(fmt::format("{}/{}", k, first.spec.count)));
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 10) list += fmt::format(", ... ({} in all)", missing.size());
    throw Error(fmt::format("--combine: {} of {} shards missing: {}", missing.size(), first.spec.count, list));
  }

  NavigationCombined c;
  c.options = OptionsFromJson(first.options, first.path);
  c.options.shard.clear();
  // The grid the options give must be the one the shards ran.
  const std::vector<std::size_t> order = NavigationGridOrder(c.options);
  Require(order.size() == first.grid_episodes,
          fmt::format("--combine: {}: its options give {} episodes, the file says {}", first.path, order.size(),
                      first.grid_episodes));
  std::vector<NavigationEpisode> episodes(order.size());
  std::vector<char> seen(order.size(), 0);
  for (const auto& [k, s] : by_index) {
    c.files.push_back(s->path);
    const FrameRange range = ShardFrames(order.size(), s->spec);
    std::vector<std::size_t> expected(order.begin() + range.first, order.begin() + range.end);
    std::sort(expected.begin(), expected.end());
    Require(expected == s->grid_indices,
            fmt::format("--combine: {}: its episodes are not shard {} of {} of this grid", s->path, k,
                        first.spec.count));
    for (std::size_t i = 0; i < s->episodes.size(); ++i) {
      episodes[s->grid_indices[i]] = s->episodes[i];
      seen[s->grid_indices[i]] = 1;
    }
    c.result.seconds += s->seconds;
  }
  Require(std::all_of(seen.begin(), seen.end(), [](char x) { return x != 0; }),
          "--combine: the shards do not cover the grid");
  c.result.episodes = std::move(episodes);
  SummarizeNavigation(&c.result);
  return c;
}

}  // namespace robohop
