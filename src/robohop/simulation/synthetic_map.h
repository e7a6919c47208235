// Synthetic maps of any size for benchmarks and scale tests: frames of
// random segment centroids whose descriptors persist along tracks (each
// segment continues a segment of the previous frame with some probability,
// with small noise), so Eq. 1 finds realistic inter-image edges.
#pragma once

#include <cstdint>

#include "robohop/core/map.h"

namespace robohop {

struct SyntheticMapOptions {
  int frames = 200;            // >= 1
  int nodes_per_frame = 50;    // >= 1
  int descriptor_dim = 384;    // >= 1
  int width = 320, height = 180;
  float persistence = 0.8f;    // probability a segment continues a track, [0, 1]
  float noise = 0.15f;         // descriptor noise per frame along a track, >= 0
  std::uint32_t seed = 1;
  bool build_edges = true;     // Delaunay intra + Eq. 1 inter edges (default theta)

  bool IsValid(std::string* error) const;
};

// Frames, nodes (empty masks: area and bbox from a small box around the
// centroid), l2-normalized descriptors, and optionally edges.
TopologicalMap MakeSyntheticMap(const SyntheticMapOptions& options);

}  // namespace robohop
