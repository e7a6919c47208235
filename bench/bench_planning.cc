// Target: a plan on a 1,000,000-node map < 100 ms, one thread. Also the
// distance from every node to a goal set (one search), and the navigation
// field (hops + track steps, one Dijkstra).
#include <benchmark/benchmark.h>

#include "bench_common.h"
#include "robohop/planning/planner.h"

namespace robohop::bench {
namespace {

// Frame to frame, as `robohop plan --from-frame 0 --to-frame LAST` plans
// (and as the README's row reads): every node of the first frame is a
// source, every node of the last frame a target, one multi-source search.
void BM_PlanFirstToLastFrame(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const PlanMode mode = static_cast<PlanMode>(state.range(1));
  const TopologicalMap& map = CachedMap(nodes / 50, 50, 8);
  const Planner planner(map, mode);
  const auto sources = planner.NodesOfFrame(FrameId(0));
  const auto targets = planner.NodesOfFrame(FrameId(static_cast<std::uint32_t>(map.NumFrames() - 1)));
  int cost = 0;
  bool found = false;
  for (auto _ : state) {
    PlanResult plan = planner.Plan(sources, targets);
    cost = plan.cost;
    found = plan.status == PlanResult::Status::kFound;
    benchmark::DoNotOptimize(plan.nodes.data());
  }
  if (!found) state.SkipWithError("no path from the first frame to the last");
  state.counters["nodes"] = static_cast<double>(map.NumNodes());
  state.counters["sources"] = static_cast<double>(sources.size());
  state.counters["targets"] = static_cast<double>(targets.size());
  state.counters["cost"] = cost;
  state.SetLabel(PlanModeName(mode));
}
BENCHMARK(BM_PlanFirstToLastFrame)
    ->Args({1000000, static_cast<int>(PlanMode::kIntraDt)})
    ->Args({1000000, static_cast<int>(PlanMode::kIntraAll)})
    ->Args({100000, static_cast<int>(PlanMode::kIntraDt)})
    ->Unit(benchmark::kMillisecond);

void BM_DistancesToGoal(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const TopologicalMap& map = CachedMap(nodes / 50, 50, 8);
  const Planner planner(map, PlanMode::kIntraDt);
  const auto goals = planner.NodesOfFrame(FrameId(static_cast<std::uint32_t>(map.NumFrames() / 2)));
  for (auto _ : state) {
    std::vector<int> d = planner.DistancesTo(goals);
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["nodes"] = static_cast<double>(map.NumNodes());
}
BENCHMARK(BM_DistancesToGoal)->Arg(1000000)->Arg(10000)->Unit(benchmark::kMillisecond);

// The navigation field: hops and track steps in one lexicographic Dijkstra
// (GoalDistances, once per episode), against the 0-1 BFS above.
void BM_DistanceFieldToGoal(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const TopologicalMap& map = CachedMap(nodes / 50, 50, 8);
  const Planner planner(map, PlanMode::kIntraDt);
  const auto goals = planner.NodesOfFrame(FrameId(static_cast<std::uint32_t>(map.NumFrames() / 2)));
  for (auto _ : state) {
    Planner::DistanceField f = planner.DistanceFieldTo(goals);
    benchmark::DoNotOptimize(f.track_steps.data());
  }
  state.counters["nodes"] = static_cast<double>(map.NumNodes());
}
BENCHMARK(BM_DistanceFieldToGoal)->Arg(1000000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
