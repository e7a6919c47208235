#include "robohop/simulation/synthetic_map.h"

#include <random>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"

namespace robohop {

bool SyntheticMapOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { if (error) *error = m; return false; };
  if (frames < 1) return fail("frames must be >= 1");
  if (nodes_per_frame < 1) return fail("nodes_per_frame must be >= 1");
  if (descriptor_dim < 1) return fail("descriptor_dim must be >= 1");
  if (width < 8 || height < 8) return fail("width and height must be >= 8");
  if (!(persistence >= 0.f && persistence <= 1.f)) return fail("persistence must be in [0, 1]");
  if (!(noise >= 0.f)) return fail("noise must be >= 0");
  return true;
}

TopologicalMap MakeSyntheticMap(const SyntheticMapOptions& o) {
  RequireValid(o, "invalid synthetic map options");
  std::mt19937 rng(o.seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  TopologicalMap map;
  map.descriptor_name = "synthetic";
  const std::size_t n = static_cast<std::size_t>(o.frames) * o.nodes_per_frame;
  map.frames.reserve(o.frames);
  map.nodes.reserve(n);
  map.segments.reserve(n);
  map.descriptors.resize(static_cast<Eigen::Index>(n), o.descriptor_dim);
  // An empty mask of the frame size shared by all nodes (masks are not
  // needed by the operations benchmarked; area and bbox are set).
  RleMask empty{o.height, o.width, {static_cast<std::uint32_t>(o.height * o.width)}};
  const float step = o.noise / std::sqrt(static_cast<float>(o.descriptor_dim));
  for (int f = 0; f < o.frames; ++f) {
    map.frames.push_back({FrameId(static_cast<std::uint32_t>(f)), "", o.width, o.height});
    for (int k = 0; k < o.nodes_per_frame; ++k) {
      const std::size_t id = map.nodes.size();
      Node node;
      node.id = NodeId(static_cast<std::uint32_t>(id));
      node.frame = FrameId(static_cast<std::uint32_t>(f));
      node.segment_index = static_cast<std::uint32_t>(k);
      const bool continues = f > 0 && uni(rng) < o.persistence;
      auto row = map.descriptors.row(static_cast<Eigen::Index>(id));
      if (continues) {
        const std::size_t prev = id - static_cast<std::size_t>(o.nodes_per_frame);
        const Node& p = map.nodes[prev];
        node.x = std::clamp(p.x + (uni(rng) - 0.5f) * 8.f, 0.f, o.width - 1.f);
        node.y = std::clamp(p.y + (uni(rng) - 0.5f) * 8.f, 0.f, o.height - 1.f);
        row = map.descriptors.row(static_cast<Eigen::Index>(prev));
        for (int d = 0; d < o.descriptor_dim; ++d) row(d) += step * gauss(rng);
      } else {
        node.x = uni(rng) * (o.width - 1);
        node.y = uni(rng) * (o.height - 1);
        for (int d = 0; d < o.descriptor_dim; ++d) row(d) = gauss(rng);
      }
      row.normalize();
      Segment s;
      s.mask = empty;
      s.centroid_x = node.x;
      s.centroid_y = node.y;
      s.area = 64;
      s.bbox = {static_cast<int>(node.x), static_cast<int>(node.y), 1, 1};
      map.nodes.push_back(node);
      map.segments.push_back(std::move(s));
    }
  }
  if (o.build_edges) {
    map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
    GraphOptions g;
    std::vector<Edge> inter = BuildInterEdges(map, g);
    map.edges.insert(map.edges.end(), inter.begin(), inter.end());
  }
  return map;
}

}  // namespace robohop
