// Test-only helpers: small synthetic maps for the graph and planning tests.
// Header-only; not part of the library.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "robohop/core/map.h"

namespace robohop::testing {

// A map with frames of the given sizes, nodes at uniform random pixel
// positions in [0, 640) x [0, 480), and random l2-normalized descriptors of
// `dims` columns (0: no descriptor columns). No edges.
inline TopologicalMap RandomMap(const std::vector<int>& frame_sizes, int dims,
                                std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(0.f, 640.f), uy(0.f, 480.f);
  std::normal_distribution<float> gauss(0.f, 1.f);
  TopologicalMap map;
  for (std::size_t f = 0; f < frame_sizes.size(); ++f) {
    map.frames.push_back(Frame{FrameId(static_cast<std::uint32_t>(f)), "", 640, 480});
    for (int k = 0; k < frame_sizes[f]; ++k) {
      Node n;
      n.id = NodeId(static_cast<std::uint32_t>(map.nodes.size()));
      n.frame = FrameId(static_cast<std::uint32_t>(f));
      n.segment_index = static_cast<std::uint32_t>(k);
      n.x = ux(rng);
      n.y = uy(rng);
      map.nodes.push_back(n);
      map.segments.emplace_back();
    }
  }
  map.descriptors.resize(static_cast<Eigen::Index>(map.nodes.size()), dims);
  for (Eigen::Index i = 0; i < map.descriptors.rows(); ++i)
    for (Eigen::Index j = 0; j < dims; ++j) map.descriptors(i, j) = gauss(rng);
  NormalizeRows(map.descriptors);
  return map;
}

}  // namespace robohop::testing
