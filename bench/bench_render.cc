// Simulator targets: Renderer::Render at 320x240, hfov 120, >= 100 frames/s
// on one core (issue 5). Also the teach-run planning and one geodesic field
// (occupancy grid + Dijkstra) of a generated 4-room world.
#include <benchmark/benchmark.h>

#include "robohop/simulation/indoor_world.h"

namespace robohop::bench {
namespace {

const simulation::World& BenchWorld() {
  static const simulation::World world = [] {
    simulation::WorldOptions options;
    options.seed = 3;
    options.min_objects = options.max_objects = 60;  // the densest default world
    return simulation::World::Generate(options);
  }();
  return world;
}

void BM_RenderFrame(benchmark::State& state) {
  const simulation::World& world = BenchWorld();
  simulation::CameraOptions camera;
  camera.width = static_cast<int>(state.range(0));
  camera.height = static_cast<int>(state.range(1));
  simulation::Renderer renderer(world, camera);
  const simulation::TeachRun run = simulation::PlanTeachRun(world, simulation::TeachOptions{});
  std::size_t k = 0;
  for (auto _ : state) {
    const simulation::RenderedFrame& f = renderer.Render(run.poses[k++ % run.poses.size()]);
    benchmark::DoNotOptimize(f.bgr.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.counters["objects"] = static_cast<double>(world.objects().size());
}
BENCHMARK(BM_RenderFrame)->Args({320, 240})->Args({640, 480})->Unit(benchmark::kMillisecond);

void BM_PlanTeachRun(benchmark::State& state) {
  const simulation::World& world = BenchWorld();
  std::size_t poses = 0;
  for (auto _ : state) poses = simulation::PlanTeachRun(world, simulation::TeachOptions{}).poses.size();
  state.counters["poses"] = static_cast<double>(poses);
}
BENCHMARK(BM_PlanTeachRun)->Unit(benchmark::kMillisecond);

void BM_GeodesicFieldToObject(benchmark::State& state) {
  const simulation::World& world = BenchWorld();
  const int id = world.objects().front().instance_id;
  for (auto _ : state) {
    const simulation::GeodesicField field = simulation::GeodesicField::ToObject(world, id, 0.2);
    benchmark::DoNotOptimize(field.At(world.objects().back().center));
  }
}
BENCHMARK(BM_GeodesicFieldToObject)->Unit(benchmark::kMillisecond);

void BM_GenerateWorld(benchmark::State& state) {
  std::uint32_t seed = 1;
  for (auto _ : state) {
    simulation::WorldOptions options;
    options.seed = seed++;
    benchmark::DoNotOptimize(simulation::World::Generate(options).objects().size());
  }
}
BENCHMARK(BM_GenerateWorld)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
