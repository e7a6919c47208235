// Merging sessions (issue 26): `robohop merge` of N synthetic sessions of
// 10k nodes each (cli::RunMerge, the function the command runs: read every
// file's graph for the checks, load each file, append, link each appended
// session to those before it, write the merged map atomically). The session
// files are written once per size, untimed. Counters: nodes merged, the
// merged file's bytes, the cross-session edges and frame pairs linking
// examined, and the peak resident memory this fixture adds (cli/
// bench_measure.h, as BM_SaveAndLoadMap), in total and per node.
//
//   build/bench/robohop_bench --benchmark_filter=BM_MergeSessionFiles
//
// The synthetic sessions are unrelated random maps (no place is seen twice),
// so linking finds few edges but does all its retrieval: every node of a
// session votes against every node of the sessions before it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_common.h"
#include "robohop/cli/bench_measure.h"
#include "robohop/cli/session_commands.h"
#include "robohop/storage/map_store.h"

namespace robohop::bench {
namespace {
namespace fs = std::filesystem;

// Writes `sessions` synthetic maps of `nodes` nodes (50 per frame, 320x180,
// `dim`-dimensional descriptors) into `dir`, each with a session record of
// its own; returns their paths. Kept between runs of the same size.
std::vector<std::string> SessionFiles(const fs::path& dir, int sessions, int nodes, int dim) {
  fs::create_directories(dir);
  std::vector<std::string> paths;
  for (int i = 0; i < sessions; ++i) {
    const std::string path = (dir / ("session_" + std::to_string(i) + ".db")).string();
    paths.push_back(path);
    if (fs::exists(path)) continue;
    SyntheticMapOptions o;
    o.nodes_per_frame = 50;
    o.frames = std::max(1, nodes / o.nodes_per_frame);
    o.descriptor_dim = dim;
    o.seed = static_cast<std::uint32_t>(1000 + i);
    TopologicalMap map = MakeSyntheticMap(o);
    char id[33];
    std::snprintf(id, sizeof id, "%016x%016x", 0xbe7c4u, static_cast<unsigned>(i));
    Session s;
    s.id = id;
    s.name = "synthetic-" + std::to_string(i);
    s.build_options_json = map.build_options_json;
    s.descriptor_name = map.descriptor_name;
    s.descriptor_dim = map.descriptors.cols();
    map.sessions = {s};
    SaveNewMap(map, path);
  }
  return paths;
}

void BM_MergeSessionFiles(benchmark::State& state) {
  namespace mem = cli::internal;
  const int sessions = static_cast<int>(state.range(0)), nodes = static_cast<int>(state.range(1));
  const int dim = static_cast<int>(state.range(2));
  const fs::path dir = fs::temp_directory_path() / ("robohop_bench_merge_" + std::to_string(sessions) + "x" +
                                                    std::to_string(nodes) + "x" + std::to_string(dim));
  cli::MergeCommand c;
  c.inputs = SessionFiles(dir, sessions, nodes, dim);
  c.output = (dir / "merged.db").string();
  c.overwrite = true;
  c.progress = false;
  mem::TrimHeap();
  const double rss_before = mem::CurrentRssBytes();
  const bool exact = mem::ResetPeakRss();
  const double peak_before = exact ? rss_before : mem::PeakRssBytes();
  cli::MergeCommandReport report;
  for (auto _ : state) report = cli::RunMerge(c);
  const double grown = std::max(0.0, mem::PeakRssBytes() - peak_before);
  state.counters["nodes"] = static_cast<double>(report.merge.nodes);
  state.counters["file_bytes"] = static_cast<double>(fs::file_size(c.output));
  state.counters["cross_session_edges"] = static_cast<double>(report.merge.added_cross_session_edges);
  state.counters["frame_pairs"] = static_cast<double>(report.merge.frame_pairs_examined);
  state.counters["peak_rss_bytes"] = grown;
  state.counters["peak_rss_bytes_per_node"] = grown / static_cast<double>(std::max<std::size_t>(1, report.merge.nodes));
  state.counters["peak_exact"] = exact ? 1 : 0;
  fs::remove(c.output);
}
// {sessions, nodes per session, descriptor dimension}: 8 sessions (the
// issue's "merge of 8 maps"), 16, and the 100 x 10k = 1M-node merge, with
// 64- and 384-dimensional descriptors. Linking is quadratic in the nodes
// (each session's nodes vote against all earlier ones: ~N^2 / 2 x D
// multiply-adds), so the 1M-node runs take long; pick one with
// --benchmark_filter='BM_MergeSessionFiles/100/10000/64'.
BENCHMARK(BM_MergeSessionFiles)
    ->Args({8, 10000, 384})
    ->Args({16, 10000, 384})
    ->Args({100, 10000, 64})
    ->Args({100, 10000, 384})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace robohop::bench
