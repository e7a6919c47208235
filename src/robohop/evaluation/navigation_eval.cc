// The navigation suite: seeds x episodes x settings x modes x splits.
#include "robohop/evaluation/navigation_eval.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/evaluation/navigation_eval_world.h"
#include "robohop/mapping/shards.h"

namespace robohop {

const char* EpisodeModeName(const std::optional<navigation::ControllerMode>& mode) {
  return mode ? fields::NameOf(*mode) : "random";
}

NavigationEvalOptions::NavigationEvalOptions() {
  // Ground truth: the same instance scores >= 0.957, another <= 0.083.
  navigator_ground_truth.continuous.match_threshold = 0.9f;
  navigator_ground_truth.discrete.match_threshold = 0.9f;
}

bool NavigationEvalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!fields::CheckRanges(*this, error)) return false;
  if (seeds.empty()) return fail("seeds must not be empty");
  if (modes.empty()) return fail("modes must not be empty");
  if (splits.empty()) return fail("splits must not be empty");
  if (settings.empty()) return fail("settings must not be empty");
  if (change > 0)
    for (const NavigationSetting s : settings)
      if (s != NavigationSetting::kClassical)
        return fail(std::string("change > 0 evaluates the classical setting alone (its first, second and merged "
                                "maps), got setting ") + fields::NameOf(s));
  if (change > 0 && change_maps.empty()) return fail("change_maps must not be empty");
  for (const NavigationMapKind m : change_maps)
    if (m == NavigationMapKind::kTeach)
      return fail("change_maps: first, second or merged (the maps of a change), got teach");
  if (!shard.empty()) {
    try {
      ParseShardSpec(shard, "shard");
    } catch (const Error& e) {
      return fail(e.what());
    }
    if (output_dir.empty()) return fail("shard " + shard + " needs output_dir (where its partial result goes)");
    if (change > 0) return fail("shard: sharding a run with change > 0 (its per-seed merges) is not supported yet");
  }
  return world.IsValid(error) && camera.IsValid(error) && robot.IsValid(error) && teach.IsValid(error) &&
         build.IsValid(error) && navigation_map.IsValid(error) && navigator.IsValid(error) &&
         navigator_ground_truth.IsValid(error) && merge.IsValid(error);
}

std::vector<std::uint32_t> ParseSeedList(const std::string& text) {
  NavigationEvalOptions o;
  fields::SetByName(o, "seeds", text);  // the declared syntax: N, A-B, comma lists
  Require(!o.seeds.empty(), "seeds: empty list");
  return o.seeds;
}

namespace {

template <typename F>
void ParallelFor(std::size_t n, int threads, F&& f) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t t = std::min<std::size_t>(n, threads > 0 ? threads : hw);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex mu;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

struct Job {
  std::size_t seed_index;
  int episode;
  NavigationSetting setting;
  navigation::ControllerMode mode;
  NavigationSplit split;
  NavigationMapKind map;
};

// The grid in the single run's order.
std::vector<Job> GridJobs(const NavigationEvalOptions& o) {
  std::vector<Job> jobs;
  std::vector<NavigationMapKind> maps{NavigationMapKind::kTeach};
  if (o.change > 0) {  // the listed maps, in the declared order, each once
    maps.clear();
    for (const NavigationMapKind m : {NavigationMapKind::kFirst, NavigationMapKind::kSecond, NavigationMapKind::kMerged})
      if (o.RunsChangeMap(m)) maps.push_back(m);
  }
  for (const NavigationSetting setting : o.settings)
    for (const navigation::ControllerMode mode : o.modes) {
      if (setting == NavigationSetting::kRandomWalk && mode != o.modes.front()) continue;  // no modes for it
      for (const NavigationSplit split : o.splits)
        for (std::size_t s = 0; s < o.seeds.size(); ++s)
          for (const NavigationMapKind map : maps)
            for (int e = 0; e < o.episodes; ++e) jobs.push_back({s, e, setting, mode, split, map});
    }
  return jobs;
}

// Writes episodes.csv (a whole run's, or the combined shards': csv_file)
// and the failed episodes' figures of those whose seed has a world in
// `worlds` (a whole run's or a shard's).
void WriteOutputs(const NavigationEvalResult& r, const NavigationEvalOptions& o,
                  const std::vector<std::unique_ptr<internal::SeedWorld>>& worlds, bool csv_file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(o.output_dir) / "failures", ec);
  Require(!ec, "--output: cannot create " + o.output_dir + ": " + ec.message());
  const std::string csv_path = (fs::path(o.output_dir) / "episodes.csv").string();
  std::ofstream csv;
  if (csv_file) {
    csv.open(csv_path);
    Require(static_cast<bool>(csv), "--output: cannot write " + csv_path);
    csv << "seed,episode,setting,mode,split,goal_instance,goal_category,goal_frame,goal_nodes,start_distance,"
           "final_distance,path_length,steps,collisions,success,spl,soft_spl,final_state,map\n";
  }
  for (const NavigationEpisode& e : r.episodes) {
    const char* setting = fields::NameOf(e.setting);
    const char* mode = EpisodeModeName(e.mode);
    const char* split = fields::NameOf(e.split);
    const char* map = fields::NameOf(e.map);
    if (csv_file)
      csv << fmt::format("{},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{},{},{},{:.4f},{:.4f},{},{}\n", e.seed,
                         e.episode, setting, mode, split, e.goal_instance, e.goal_category, e.goal_frame,
                         e.goal_nodes, e.start_distance, e.final_distance, e.path_length, e.steps,
                         e.collisions, e.success ? 1 : 0, e.spl, e.soft_spl, e.final_state, map);
    if (e.success) continue;
    const auto w = std::find_if(worlds.begin(), worlds.end(), [&](const auto& p) { return p && p->seed == e.seed; });
    if (w == worlds.end()) continue;  // combined shards: each shard drew its own
    const cv::Mat fig = simulation::DrawTopDown((*w)->world, {(*w)->teach.poses, e.trajectory}, 40, e.goal_instance);
    const std::string png = (fs::path(o.output_dir) / "failures" /
                             fmt::format("seed{}_ep{}_{}_{}_{}{}.png", e.seed, e.episode, setting, mode, split,
                                         e.map == NavigationMapKind::kTeach ? "" : std::string("_") + map))
                                .string();
    WriteImage(png, fig, "--output");
  }
}

}  // namespace

NavigationEvalResult EvaluateNavigation(const NavigationEvalOptions& o) {
  RequireValid(o, "invalid navigation evaluation options");
  const auto t0 = std::chrono::steady_clock::now();
  auto has = [&](NavigationSetting s) { return std::find(o.settings.begin(), o.settings.end(), s) != o.settings.end(); };
  std::vector<Job> jobs = GridJobs(o);
  NavigationEvalResult r;
  // A shard: its range of the seed-first order, run in the single run's order.
  if (!o.shard.empty()) {
    const ShardSpec spec = ParseShardSpec(o.shard, "--shard");
    const std::vector<std::size_t> order = NavigationGridOrder(o);
    const FrameRange range = ShardFrames(order.size(), spec);
    r.shard = ShardText(spec);
    r.grid_episodes = jobs.size();
    r.grid_indices.assign(order.begin() + range.first, order.begin() + range.end);
    std::sort(r.grid_indices.begin(), r.grid_indices.end());
    std::vector<Job> mine;
    for (const std::size_t i : r.grid_indices) mine.push_back(jobs[i]);
    jobs = std::move(mine);
  }
  // The seed worlds the jobs need (every seed for a whole run), each as a
  // whole run prepares it.
  std::vector<char> needed(o.seeds.size(), 0);
  for (const Job& j : jobs) needed[j.seed_index] = 1;
  std::vector<std::size_t> prepare;
  for (std::size_t i = 0; i < o.seeds.size(); ++i)
    if (needed[i]) prepare.push_back(i);
  std::vector<std::unique_ptr<internal::SeedWorld>> worlds(o.seeds.size());
  ParallelFor(prepare.size(), o.threads, [&](std::size_t k) {
    const std::size_t i = prepare[k];
    worlds[i] = internal::PrepareSeed(o.seeds[i], o, has(NavigationSetting::kClassical), has(NavigationSetting::kGroundTruth));
  });
  if (o.change > 0 && has(NavigationSetting::kClassical))
    for (const auto& w : worlds) {
      if (!w || !w->classical_merged) continue;  // a shard's other seeds; the merged map not listed
      NavigationSeedMerge m;
      m.seed = w->seed;
      m.first_frames = w->classical_first->map().NumFrames();
      m.second_frames = w->classical->map().NumFrames();
      m.first_nodes = w->classical_first->map().NumNodes();
      m.second_nodes = w->classical->map().NumNodes();
      m.cross_session_edges = w->classical_merged->map().CountEdges(EdgeType::kCrossSession);
      m.stale_nodes = w->classical_merged->map().stale_nodes.size();
      m.changes = w->world.changes();
      internal::CheckMerge(*w, o, &m);
      r.merges.push_back(std::move(m));
    }
  r.episodes.resize(jobs.size());
  ParallelFor(jobs.size(), o.threads, [&](std::size_t i) {
    const Job& j = jobs[i];
    r.episodes[i] = internal::RunEpisode(*worlds[j.seed_index], j.episode, j.setting, j.mode, j.split, o, j.map);
  });
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SummarizeNavigation(&r);
  if (!o.output_dir.empty()) {
    WriteOutputs(r, o, worlds, /*csv_file=*/o.shard.empty());  // a shard: its figures, and its partial result
    if (!o.shard.empty()) WriteNavigationShard(o, r, o.output_dir);
  }
  return r;
}

void SummarizeNavigation(NavigationEvalResult* result) {
  NavigationEvalResult& r = *result;
  r.summaries.clear();
  r.success_rate = r.spl = r.soft_spl = 0;
  using Key = std::tuple<NavigationSetting, std::optional<navigation::ControllerMode>, NavigationSplit,
                         NavigationMapKind>;
  std::map<Key, NavigationSummary> groups;
  std::vector<Key> order;
  long steps = 0;
  for (const NavigationEpisode& e : r.episodes) {
    const auto key = std::make_tuple(e.setting, e.mode, e.split, e.map);
    auto [it, fresh] = groups.try_emplace(key);
    if (fresh) order.push_back(key);
    NavigationSummary& g = it->second;
    g.setting = e.setting, g.mode = e.mode, g.split = e.split, g.map = e.map;
    ++g.episodes;
    g.success_rate += e.success;
    g.spl += e.spl;
    g.soft_spl += e.soft_spl;
    g.collisions += e.collisions;
    g.steps += e.steps;
    r.success_rate += e.success;
    r.spl += e.spl;
    r.soft_spl += e.soft_spl;
    steps += e.steps;
  }
  for (const auto& key : order) {
    NavigationSummary g = groups[key];
    g.success_rate /= g.episodes, g.spl /= g.episodes, g.soft_spl /= g.episodes;
    g.collisions /= g.episodes, g.steps /= g.episodes;
    r.summaries.push_back(g);
  }
  const double n = std::max<std::size_t>(1, r.episodes.size());
  r.success_rate /= n, r.spl /= n, r.soft_spl /= n;
  r.seconds_per_step = steps > 0 ? r.seconds / steps : 0;
}

std::vector<std::size_t> NavigationGridOrder(const NavigationEvalOptions& o) {
  const std::vector<Job> jobs = GridJobs(o);
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return jobs[a].seed_index < jobs[b].seed_index; });
  return order;
}

void WriteNavigationEpisodesCsv(const NavigationEvalResult& r, const std::string& output_dir) {
  NavigationEvalOptions o;
  o.output_dir = output_dir;
  WriteOutputs(r, o, {}, /*csv_file=*/true);
}

}  // namespace robohop
