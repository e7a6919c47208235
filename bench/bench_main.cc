#include <benchmark/benchmark.h>

#include "bench_common.h"

namespace robohop::bench {

const TopologicalMap& CachedMap(int frames, int nodes_per_frame, int dim) {
  static std::map<std::tuple<int, int, int>, std::unique_ptr<TopologicalMap>> cache;
  auto& slot = cache[{frames, nodes_per_frame, dim}];
  if (!slot) {
    SyntheticMapOptions o;
    o.frames = frames;
    o.nodes_per_frame = nodes_per_frame;
    o.descriptor_dim = dim;
    slot = std::make_unique<TopologicalMap>(MakeSyntheticMap(o));
  }
  return *slot;
}

}  // namespace robohop::bench

BENCHMARK_MAIN();
