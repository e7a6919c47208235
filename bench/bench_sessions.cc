// Merging sessions (issue 26): `robohop merge` of N synthetic sessions of
// 10k nodes each (cli::RunMerge, the function the command runs: read every
// file's graph for the checks, load each file, append, link each appended
// session to those before it, write the merged map atomically). The session
// files are written once per size, untimed. Counters: nodes merged, the
// merged file's bytes, the cross-session edges and frame pairs linking
// examined, the sessions left disconnected from the first, and the peak
// resident memory this fixture adds (cli/
// bench_measure.h, as BM_SaveAndLoadMap), in total and per node.
//
//   build/bench/robohop_bench --benchmark_filter=BM_MergeSessionFiles
//
// Unrelated sessions (no place is seen twice): linking does all its
// retrieval and finds nothing. Revisits (one map seen again with noise):
// about 5 verified frame pairs and 250 cross-session edges per frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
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
// Unrelated: a map of its own per session (seed 1000 + i). Revisits: every
// session is one map (seed 1000) seen again, its descriptors moved by noise
// of norm 0.1 (seeded by the session; cosine ~0.99 between two sessions)
// and renormalized, its segments, edges and frames the same.
std::vector<std::string> SessionFiles(const fs::path& dir, int sessions, int nodes, int dim, bool revisit) {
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
    o.seed = static_cast<std::uint32_t>(1000 + (revisit ? 0 : i));
    TopologicalMap map = MakeSyntheticMap(o);
    if (revisit) {
      std::mt19937 rng(static_cast<std::uint32_t>(2000 + i));
      std::normal_distribution<float> gauss(0.f, 0.1f / std::sqrt(static_cast<float>(dim)));
      for (Eigen::Index k = 0; k < map.descriptors.size(); ++k) map.descriptors.data()[k] += gauss(rng);
      NormalizeRows(map.descriptors);
    }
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

// `exhaustive`: LinkOptions::prefilter_frames 0 (every node votes against
// every earlier node), else the defaults.
void MergeSessionFiles(benchmark::State& state, bool exhaustive) {
  namespace mem = cli::internal;
  const int sessions = static_cast<int>(state.range(0)), nodes = static_cast<int>(state.range(1));
  const int dim = static_cast<int>(state.range(2));
  const bool revisit = state.range(3) != 0;
  const fs::path dir = fs::temp_directory_path() / ("robohop_bench_merge_" + std::to_string(sessions) + "x" +
                                                    std::to_string(nodes) + "x" + std::to_string(dim) +
                                                    (revisit ? "_revisit" : ""));
  cli::MergeCommand c;
  c.inputs = SessionFiles(dir, sessions, nodes, dim, revisit);
  c.output = (dir / "merged.db").string();
  c.overwrite = true;
  c.progress = false;
  if (exhaustive) c.merge.link.prefilter_frames = 0;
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
  state.counters["disconnected_sessions"] = static_cast<double>(report.merge.disconnected_sessions.size());
  state.counters["peak_rss_bytes"] = grown;
  state.counters["peak_rss_bytes_per_node"] = grown / static_cast<double>(std::max<std::size_t>(1, report.merge.nodes));
  state.counters["peak_exact"] = exact ? 1 : 0;
  fs::remove(c.output);
}
void BM_MergeSessionFiles(benchmark::State& state) { MergeSessionFiles(state, false); }
void BM_MergeSessionFilesExhaustive(benchmark::State& state) { MergeSessionFiles(state, true); }

// {sessions, nodes per session, descriptor dimension, revisits}: 8 sessions
// (the "merge of 8 maps"), 16, 32 and the 100 x 10k = 1M-node merge,
// with 64- and 384-dimensional descriptors, of unrelated sessions (0) and of
// revisits (1). Pick one with e.g.
// --benchmark_filter='BM_MergeSessionFiles/100/10000/64/0'.
//
// Measured (docs/SCALE.md "Merge"; nice -n 10 on the 2-core VM shared with
// four other jobs, load 4-6: wall / main-thread CPU s, peak RSS increase):
//   sessions  unrelated 64-d        unrelated 384-d       revisits 64-d
//   8         5.2 / 2.2, 96 MB      9.2 / 3.8, 414 MB     4.3 / 2.9, 128 MB
//   16        10.0 / 4.3, 194 MB    18.5 / 7.5, 820 MB    15.4 / 6.8, 235 MB
//   32        19.8 / 8.8, 373 MB    35.0 / 16.0, 1.62 GB  39.5 / 14.5, 465 MB
//   100 (1M)  62.3 / 30.9, 1.10 GB  67.0 / 53.3, 4.97 GB  101 / 52.6, 1.43 GB
// (/usr/bin/time -v maximum RSS of the 100-session runs: 1.24, 5.0, 1.55 GB.)
// Exhaustive (prefilter_frames 0), the same hour: unrelated 384-d 8 / 16:
// 31.2 / 118 s wall (21.8 / 81.3 s CPU); revisits 8 / 16: 15.4 / 49.8 s,
// the same cross-session edges as with the prefilter (249.9k, 649.9k).
BENCHMARK(BM_MergeSessionFiles)
    ->Args({8, 10000, 64, 0})
    ->Args({16, 10000, 64, 0})
    ->Args({32, 10000, 64, 0})
    ->Args({100, 10000, 64, 0})
    ->Args({8, 10000, 384, 0})
    ->Args({16, 10000, 384, 0})
    ->Args({32, 10000, 384, 0})
    ->Args({100, 10000, 384, 0})
    ->Args({8, 10000, 64, 1})
    ->Args({16, 10000, 64, 1})
    ->Args({32, 10000, 64, 1})
    ->Args({100, 10000, 64, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
// The exhaustive search of before prefilter_frames (quadratic: each
// session's nodes against all earlier nodes, ~N^2 / 2 x D multiply-adds).
BENCHMARK(BM_MergeSessionFilesExhaustive)
    ->Args({8, 10000, 384, 0})
    ->Args({16, 10000, 384, 0})
    ->Args({8, 10000, 64, 1})
    ->Args({16, 10000, 64, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace robohop::bench
