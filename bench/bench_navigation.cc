// Target: the whole per-frame navigation step (segment, describe, aggregate
// the observation, localize and control; rendering excluded) with the
// classical pipeline at 320 x 240 at 10 Hz or more (< 100 ms), one thread.
// The map is a simulator teach run (seed 1) mapped with the same pipeline.
#include <benchmark/benchmark.h>

#include "robohop/localization/localizer.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/navigation/continuous_controller.h"
#include "robohop/navigation/discrete_controller.h"
#include "robohop/navigation/goal_distances.h"
#include "robohop/navigation/localize_frame.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::bench {
namespace {

struct NavFixture {
  sim::World world = sim::World::Generate(sim::WorldOptions{});
  sim::TeachRun teach = sim::PlanTeachRun(world, sim::TeachOptions{});
  std::vector<cv::Mat> images;
  TopologicalMap map, graph;
  Matrix node_h;
  std::unique_ptr<Planner> planner;
  std::vector<NodeId> goals;
  MapBuildOptions build;

  NavFixture() {
    sim::Renderer renderer(world, sim::CameraOptions{});
    for (const auto& p : teach.poses) images.push_back(renderer.Render(p).bgr.clone());
    map = BuildMapFromImages(images, build);
    node_h = Localizer(map, LocalizerOptions{}).MapDescriptors();
    graph = nav::PlanningGraphWithout(map, nav::FlagLargeSegments(map, 0.1, 0.6));
    planner = std::make_unique<Planner>(graph, PlanMode::kIntraDt);
    const FrameId last(static_cast<std::uint32_t>(map.NumFrames() - 1));
    goals = planner->NodesOfFrame(last);
  }
};

NavFixture& Fixture() {
  static NavFixture f;
  return f;
}

// The timed per-frame step: segment, describe, aggregate, localize, control.
template <typename Controller>
void RunSteps(benchmark::State& state, NavFixture& f, FrameProcessor& processor, Controller& controller) {
  std::size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& image = f.images[(i++ * 7) % f.images.size()];
    const nav::Observation obs = nav::MakeObservation(processor.ProcessImage(image, ""), f.build.graph, 2);
    const nav::Command cmd = controller.Step(obs);
    benchmark::DoNotOptimize(cmd.omega);
  }
}

void BM_NavigationStepContinuous(benchmark::State& state) {
  NavFixture& f = Fixture();
  const nav::GoalDistances distances(*f.planner, f.goals);
  nav::ContinuousOptions opt;
  opt.match_threshold = 0.95f;
  opt.max_search_steps = 1000000;
  nav::ContinuousController controller(f.map, f.node_h, distances, opt);
  FrameProcessor processor(f.build);
  RunSteps(state, f, processor, controller);
  state.counters["map_nodes"] = static_cast<double>(f.map.NumNodes());
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NavigationStepContinuous)->Unit(benchmark::kMillisecond);

void BM_NavigationStepDiscrete(benchmark::State& state) {
  NavFixture& f = Fixture();
  FrameProcessor processor(f.build);
  std::vector<NodeId> plan = nav::PlanFromFrame(*f.planner, FrameId(0), f.goals);
  if (plan.empty()) plan = f.goals;
  nav::DiscreteOptions opt;
  opt.max_lost_steps = 1000000;
  nav::DiscreteController controller(f.map, f.node_h, plan, opt);
  RunSteps(state, f, processor, controller);
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NavigationStepDiscrete)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
