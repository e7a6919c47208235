// Targets: graph building (intra + inter, features given) for 200 frames x
// 50 segments x 384 dims < 50 ms; 2 layers of aggregation on 100,000 nodes
// x 384 dims < 250 ms. One thread.
#include <benchmark/benchmark.h>

#include "bench_common.h"
#include "robohop/graph/aggregation.h"
#include "robohop/graph/edges.h"

namespace robohop::bench {
namespace {

void BM_BuildGraph(benchmark::State& state) {
  SyntheticMapOptions o;
  o.frames = static_cast<int>(state.range(0));
  o.nodes_per_frame = static_cast<int>(state.range(1));
  o.descriptor_dim = static_cast<int>(state.range(2));
  o.build_edges = false;
  const TopologicalMap map = MakeSyntheticMap(o);
  const GraphOptions g;
  std::size_t edges = 0;
  for (auto _ : state) {
    std::vector<Edge> intra = BuildIntraEdges(map, IntraMode::kDelaunay);
    std::vector<Edge> inter = BuildInterEdges(map, g);
    edges = intra.size() + inter.size();
    benchmark::DoNotOptimize(inter.data());
  }
  state.counters["edges"] = static_cast<double>(edges);
}
BENCHMARK(BM_BuildGraph)->Args({200, 50, 384})->Unit(benchmark::kMillisecond);

void BM_Aggregate2Layers(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const TopologicalMap& map = CachedMap(nodes / 50, 50, 384);
  for (auto _ : state) {
    std::vector<Matrix> h = Aggregate(map.descriptors, map.edges, 2);
    benchmark::DoNotOptimize(h.back().data());
  }
  state.counters["nodes"] = static_cast<double>(map.NumNodes());
  state.counters["edges"] = static_cast<double>(map.edges.size());
}
BENCHMARK(BM_Aggregate2Layers)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
