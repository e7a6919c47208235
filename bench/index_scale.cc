// The retrieval index at scale (issue 28, item 1; docs/SCALE.md 'Retrieval
// index'), not a Google benchmark (each index is built once):
//   OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 build/bench/robohop_index_scale \
//     --nodes 1000000 [--dim 64] [--layers 2] [--seed 1] [--nprobe 16] [--ef-search 128] \
//     [--repeat 20] METHOD...
// A synthetic map (MakeSyntheticMap: 50 nodes a frame, descriptors that
// persist along tracks) of --nodes nodes; the indexed rows are the
// Localizer's (Eq. 2 over --layers, normalized: NodeIndexRows). The query
// segments are the map's own: 1000 frames' segments seen once more (each
// descriptor continued one more step along its track, as the next frame
// would see it), aggregated within their frame as the Localizer aggregates
// a query image. For each METHOD ("exact", "auto" or a FAISS factory):
// build seconds, index bytes per node, one frame's segments (50 queries,
// top-1) retrieval time (median of --repeat, wall and this thread's CPU,
// and the fastest wall time), recall@1 against exact
// search over all query segments. One JSON object a line.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/graph/aggregation.h"
#include "robohop/graph/edges.h"
#include "robohop/localization/index.h"
#include "robohop/localization/retrieval.h"
#include "robohop/localization/stored_index.h"
#include "robohop/simulation/synthetic_map.h"

using namespace robohop;

namespace {

// This thread's CPU seconds (the machine is shared: wall times include waits).
double ThreadCpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

// `frames` frames of `map` seen again: the same centroids, each descriptor
// one more noisy step along its track; intra edges only.
TopologicalMap QueryFrames(const TopologicalMap& map, int frames, float noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss;
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(map.NumFrames() - 1));
  const int dim = static_cast<int>(map.descriptors.cols());
  const float step = noise / std::sqrt(static_cast<float>(dim));
  TopologicalMap q;
  q.descriptor_name = map.descriptor_name;
  std::vector<float> rows;
  for (int i = 0; i < frames; ++i) {
    const FrameId f(pick(rng));
    const auto [first, last] = map.FrameNodes(f);
    const FrameId qf(static_cast<std::uint32_t>(q.frames.size()));
    Frame frame = map.frames[f.value];
    frame.id = qf;
    q.frames.push_back(frame);
    for (std::uint32_t n = first.value; n < last.value; ++n) {
      Node node = map.nodes[n];
      node.id = NodeId(static_cast<std::uint32_t>(q.nodes.size()));
      node.frame = qf;
      q.nodes.push_back(node);
      q.segments.push_back(map.segments[n]);
      for (int d = 0; d < dim; ++d) rows.push_back(map.descriptors(n, d) + step * gauss(rng));
    }
  }
  q.descriptors = Eigen::Map<Matrix>(rows.data(), static_cast<Eigen::Index>(q.nodes.size()), dim);
  NormalizeRows(q.descriptors);
  q.edges = BuildIntraEdges(q, IntraMode::kDelaunay);
  return q;
}

}  // namespace

int main(int argc, char** argv) {
  long nodes = 100000;
  int dim = 64, layers = 2, repeat = 20;
  unsigned seed = 1;
  localization::IndexOptions options;
  std::vector<std::string> methods;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--nodes") nodes = std::stol(next());
    else if (a == "--dim") dim = std::stoi(next());
    else if (a == "--layers") layers = std::stoi(next());
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(next()));
    else if (a == "--nprobe") options.nprobe = std::stoi(next());
    else if (a == "--ef-search") options.ef_search = std::stoi(next());
    else if (a == "--repeat") repeat = std::stoi(next());
    else methods.push_back(a);
  }
  if (methods.empty()) methods = {"exact", "auto"};
  auto t = std::chrono::steady_clock::now();
  SyntheticMapOptions so;
  so.nodes_per_frame = 50;
  so.frames = static_cast<int>((nodes + 49) / 50);
  so.descriptor_dim = dim;
  so.seed = seed;
  so.build_edges = layers > 0;
  const TopologicalMap map = MakeSyntheticMap(so);
  const double make_s = Seconds(t);
  t = std::chrono::steady_clock::now();
  const Matrix rows = localization::NodeIndexRows(map, layers);
  const double aggregate_s = Seconds(t);
  const TopologicalMap qmap = QueryFrames(map, 1000, so.noise, seed + 1000);
  const Matrix queries = localization::NodeIndexRows(qmap, layers);
  const Matrix frame = queries.topRows(50);
  const auto truth = RetrieveBest(queries, rows);
  std::fprintf(stderr, "map %ld nodes x %d (layers %d): made in %.1f s, aggregated in %.1f s; %ld query segments\n",
               static_cast<long>(map.NumNodes()), dim, layers, make_s, aggregate_s, static_cast<long>(queries.rows()));
  for (const std::string& method : methods) {
    localization::IndexOptions o = options;
    o.method = method;
    t = std::chrono::steady_clock::now();
    const double build_cpu0 = ThreadCpu();
    const localization::RetrievalIndex index = localization::RetrievalIndex::Build(rows, o);
    const double build_s = Seconds(t), build_cpu_s = ThreadCpu() - build_cpu0;
    std::vector<double> times, cpu;
    for (int r = 0; r < repeat; ++r) {
      t = std::chrono::steady_clock::now();
      const double c0 = ThreadCpu();
      const auto hits = index.Search(frame, 1);
      cpu.push_back(ThreadCpu() - c0);
      times.push_back(Seconds(t));
      if (hits.empty()) return 1;
    }
    std::sort(times.begin(), times.end());
    std::sort(cpu.begin(), cpu.end());
    const auto hits = index.Search(queries, 1);
    int same = 0;
    for (std::size_t q = 0; q < hits.size(); ++q) same += !hits[q].empty() && hits[q][0].index == truth[q].index;
    const nlohmann::json j = {{"nodes", map.NumNodes()},
                              {"dim", dim},
                              {"layers", layers},
                              {"method", index.MethodName()},
                              {"asked", method},
                              {"nprobe", o.nprobe},
                              {"ef_search", o.ef_search},
                              {"build_s", build_s},
                              {"build_cpu_s", build_cpu_s},
                              {"build_us_per_node", 1e6 * build_s / static_cast<double>(map.NumNodes())},
                              {"bytes_per_node", static_cast<double>(index.MemoryBytes()) / map.NumNodes()},
                              {"frame_search_ms", 1e3 * times[times.size() / 2]},
                              {"frame_search_cpu_ms", 1e3 * cpu[cpu.size() / 2]},
                              {"frame_search_min_ms", 1e3 * times[0]},
                              {"recall_at_1", static_cast<double>(same) / static_cast<double>(hits.size())},
                              {"queries", hits.size()}};
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  }
  return 0;
}
