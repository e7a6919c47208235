// Target: the whole per-frame navigation step (segment, describe, aggregate
// the observation, localize and control; rendering excluded) with the
// classical pipeline at 320 x 240 at 10 Hz or more (< 100 ms), one thread,
// through the Navigator (the tuned classical settings).
// The map is a simulator teach run (seed 1) mapped with the same pipeline.
#include <benchmark/benchmark.h>

#include "robohop/mapping/map_builder.h"
#include "robohop/navigation/navigator.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::bench {
namespace {

struct NavFixture {
  simulation::World world = simulation::World::Generate(simulation::WorldOptions{});
  simulation::TeachRun teach = simulation::PlanTeachRun(world, simulation::TeachOptions{});
  std::vector<cv::Mat> images;
  std::shared_ptr<const navigation::NavigationMap> map;
  std::vector<NodeId> goals;

  NavFixture() {
    simulation::Renderer renderer(world, simulation::CameraOptions{});
    for (const auto& p : teach.poses) images.push_back(renderer.Render(p).bgr.clone());
    const MapBuildOptions build;
    map = navigation::NavigationMap::Create(std::make_shared<const TopologicalMap>(BuildMapFromImages(images, build)),
                                     navigation::NavigationMapOptions{}, build);
    const FrameId last(static_cast<std::uint32_t>(map->map().NumFrames() - 1));
    goals = map->planner().NodesOfFrame(last);
  }
};

NavFixture& Fixture() {
  static NavFixture f;
  return f;
}

// The timed per-frame step of the Navigator (segment, describe, aggregate,
// localize, control) on teach frames in a scrambled order; an episode that
// ends (done, failed) starts again (a search from the goal, untimed).
void RunSteps(benchmark::State& state, navigation::ControllerMode mode) {
  NavFixture& f = Fixture();
  navigation::NavigatorOptions opt;
  opt.mode = mode;
  opt.continuous.max_search_steps = 1000000;
  opt.discrete.max_lost_steps = 1000000;
  opt.max_unlocalized_steps = 1000000;
  navigation::Navigator navigator(f.map, opt);
  navigator.SetGoal(f.goals);
  std::size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& image = f.images[(i++ * 7) % f.images.size()];
    const navigation::NavigationStep s = navigator.Step(image);
    benchmark::DoNotOptimize(s.command.omega);
    if (s.Final()) {
      state.PauseTiming();
      navigator.SetGoal(f.goals);
      state.ResumeTiming();
    }
  }
  state.counters["map_nodes"] = static_cast<double>(f.map->map().NumNodes());
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_NavigationStepContinuous(benchmark::State& state) { RunSteps(state, navigation::ControllerMode::kContinuous); }
BENCHMARK(BM_NavigationStepContinuous)->Unit(benchmark::kMillisecond);

void BM_NavigationStepDiscrete(benchmark::State& state) { RunSteps(state, navigation::ControllerMode::kDiscrete); }
BENCHMARK(BM_NavigationStepDiscrete)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
