// Shared fixtures for the benchmarks: synthetic maps cached per size.
#pragma once

#include <map>
#include <memory>

#include "robohop/simulation/synthetic_map.h"

namespace robohop::bench {

// A synthetic map with `frames` x `nodes_per_frame` nodes, edges built,
// cached for the process lifetime.
const TopologicalMap& CachedMap(int frames, int nodes_per_frame, int dim);

// Memory: cli/bench_measure.h (CurrentRssBytes, ResetPeakRss, PeakRssBytes),
// shared with `robohop bench`.

}  // namespace robohop::bench
