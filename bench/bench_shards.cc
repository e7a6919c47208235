// The join of a sharded build (issue 27): "the merge of 1M nodes in 20
// shards takes at most twice the time of loading those shards". Synthetic
// shards (simulation/synthetic_map.h, as bench_sessions.cc makes its
// sessions: 50 nodes a frame, 320x180, `dim`-dimensional descriptors, their
// inner edges) with a shard record each (mapping/shards.h), written once per
// size, untimed. One iteration times, on the same files:
//   load_s           LoadMap of every shard file (what any reader pays)
//   check_load_s     LoadMap of every shard file's graph (no masks, no
//                    vectors): what the graph-first checks would add (a
//                    shard folder is joined without them, each file read
//                    once; they run only when something is amiss)
//   join_s           sessions::JoinShardFiles of the folder: each file
//                    loaded in full, checked, joined, the boundary edges
//                    computed (no file written)
//   merge_command_s  cli::RunMerge with --shards (the join, then the joined
//                    map written atomically)
// and join_over_load, merge_command_over_load (the claim: join_over_load
// <= 2), the same in CPU time (load_cpu_s, join_cpu_s, merge_command_cpu_s,
// join_over_load_cpu, merge_command_over_load_cpu:
// on a shared machine wall times count the waits for a core too), the
// nodes, boundary edges and peak memory added.
//
//   build/bench/robohop_bench --benchmark_filter=BM_JoinShards
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_common.h"
#include "robohop/cli/bench_measure.h"
#include "robohop/cli/session_commands.h"
#include "robohop/mapping/shards.h"
#include "robohop/sessions/shards.h"
#include "robohop/storage/map_store.h"

namespace robohop::bench {
namespace {
namespace fs = std::filesystem;

// Writes the `shards` shard files of one synthetic build of `nodes` nodes in
// all into `dir` (kept between runs of the same size).
void ShardFiles(const fs::path& dir, int shards, int nodes, int dim) {
  fs::create_directories(dir);
  const int frames_per_shard = std::max(1, nodes / shards / 50);
  const auto count = static_cast<std::uint32_t>(shards);
  for (std::uint32_t k = 0; k < count; ++k) {
    const fs::path path = dir / ShardFileName({k, count});
    if (fs::exists(path)) continue;
    SyntheticMapOptions o;
    o.nodes_per_frame = 50;
    o.frames = frames_per_shard;
    o.descriptor_dim = dim;
    o.seed = 2000 + k;
    TopologicalMap map = MakeSyntheticMap(o);
    ShardRecord r;
    r.spec = {k, count};
    r.image_list_checksum = "5ca1ab1e5ca1ab1e5ca1ab1e5ca1ab1e";
    r.images = static_cast<std::uint64_t>(frames_per_shard) * count;
    r.first_frame = static_cast<std::uint64_t>(frames_per_shard) * k;
    r.frames = static_cast<std::uint64_t>(frames_per_shard);
    r.options_json = MapBuildOptions{}.ToJson();
    map.build_options_json = WithShardRecord(r);
    Session s;
    s.id = "5ca1ab1e5ca1ab1e0000000000000000";
    s.name = "synthetic";
    s.build_options_json = map.build_options_json;
    s.descriptor_name = map.descriptor_name;
    s.descriptor_dim = map.descriptors.cols();
    map.sessions = {s};
    SaveNewMap(map, path.string());
  }
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// This process's CPU time (the phases are single-threaded): on a shared
// machine wall times also count the waits for a core.
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_JoinShards(benchmark::State& state) {
  namespace mem = cli::internal;
  const int shards = static_cast<int>(state.range(0)), nodes = static_cast<int>(state.range(1));
  const int dim = static_cast<int>(state.range(2));
  const fs::path dir = fs::temp_directory_path() / ("robohop_bench_shards_" + std::to_string(shards) + "x" +
                                                    std::to_string(nodes) + "x" + std::to_string(dim));
  ShardFiles(dir / "shards", shards, nodes, dim);
  const std::vector<std::string> files = sessions::ListShardFiles({(dir / "shards").string()});
  cli::MergeCommand c;
  c.shards = {(dir / "shards").string()};
  c.output = (dir / "joined.db").string();
  c.overwrite = true;
  c.progress = false;
  mem::TrimHeap();
  const double rss_before = mem::CurrentRssBytes();
  const bool exact = mem::ResetPeakRss();
  const double peak_before = exact ? rss_before : mem::PeakRssBytes();
  double load_s = 0, check_s = 0, join_s = 0, merge_s = 0, load_cpu_s = 0, join_cpu_s = 0, merge_cpu_s = 0;
  sessions::ShardJoinReport report;
  for (auto _ : state) {
    using Clock = std::chrono::steady_clock;
    const double c0 = CpuSeconds();
    const auto t0 = Clock::now();
    std::size_t loaded = 0;
    for (const std::string& f : files) loaded += LoadMap(f).NumNodes();
    benchmark::DoNotOptimize(loaded);
    const auto t1 = Clock::now();
    load_cpu_s = CpuSeconds() - c0;
    MapParts graph;
    graph.masks = false;
    graph.vectors = false;
    for (const std::string& f : files) loaded += LoadMap(f, graph).NumNodes();
    benchmark::DoNotOptimize(loaded);
    check_s = Seconds(t1, Clock::now());
    const auto t1b = Clock::now();
    const double c1 = CpuSeconds();
    {
      const TopologicalMap joined = sessions::JoinShardFiles(files, &report);
      benchmark::DoNotOptimize(joined.NumNodes());
    }
    const auto t2 = Clock::now();
    join_cpu_s = CpuSeconds() - c1;
    join_s = Seconds(t1b, t2);
    const double c2 = CpuSeconds();
    cli::RunMerge(c);
    const auto t3 = Clock::now();
    merge_cpu_s = CpuSeconds() - c2;
    load_s = Seconds(t0, t1);
    merge_s = Seconds(t2, t3);
  }
  const double grown = std::max(0.0, mem::PeakRssBytes() - peak_before);
  state.counters["nodes"] = static_cast<double>(report.nodes);
  state.counters["boundary_edges"] = static_cast<double>(report.boundary_edges);
  state.counters["load_s"] = load_s;
  state.counters["join_s"] = join_s;
  state.counters["check_load_s"] = check_s;
  state.counters["merge_command_s"] = merge_s;
  state.counters["join_over_load"] = join_s / std::max(1e-9, load_s);
  state.counters["load_cpu_s"] = load_cpu_s;
  state.counters["join_cpu_s"] = join_cpu_s;
  state.counters["join_over_load_cpu"] = join_cpu_s / std::max(1e-9, load_cpu_s);
  state.counters["merge_command_over_load"] = merge_s / std::max(1e-9, load_s);
  state.counters["merge_command_cpu_s"] = merge_cpu_s;
  state.counters["merge_command_over_load_cpu"] = merge_cpu_s / std::max(1e-9, load_cpu_s);
  state.counters["peak_rss_bytes"] = grown;
  state.counters["peak_exact"] = exact ? 1 : 0;
  fs::remove(c.output);
}

// {shards, nodes in all, descriptor dimension}: the 1M nodes in 20
// shards with 64- and 384-dimensional descriptors, and a 100k-node build.
// RESULTS (2026-12-22, the shared 2-core development machine at a load
// average of 10-11, so wall times include waits; CPU times of the process;
// the binaries before and after the faster write alternately, twice each).
// merge_command = the join again plus the joined map's write (SaveNewMap):
//   1M x 64:    load 4.8, 5.3 s (3.3, 3.5 CPU), join 5.6, 5.8 s (3.7 CPU);
//               merge command 9.2, 10.2 s (6.0, 6.2 CPU): 1.90x, 1.91x wall,
//               1.81x, 1.78x CPU (before: 15.2-19.2 s, 9.3 CPU: 2.3-2.7x)
//   1M x 384:   load 9.9 s (7.0 CPU), join 19.4 s (12.3 CPU); merge command
//               29.1 s (17.9 CPU): 2.9x wall, 2.6x CPU; peak 1.9 GB added
//               (before: 45.1 s, 27.9 CPU: 4.0x; peak 3.7 GB)
//   100k x 64:  load 0.29, 0.31 s (0.19, 0.20 CPU), join 0.61, 0.58 s;
//               merge command 0.83, 0.90 s (0.52 CPU): 2.8x, 2.9x
// The write (storage: SaveNewMap's partial file with its journal in memory,
// no SQLite syncs, a 4 MiB spilling page cache; 256 rows an INSERT; masks
// checked without building messages) went from about 5.3 to 2.4 CPU s at
// 1M x 64. The "at most twice the load" holds for the whole
// command at 1M x 64, not yet at 384-d or 100k (docs/SCALE.md).
BENCHMARK(BM_JoinShards)
    ->Args({20, 100000, 64})
    ->Args({20, 1000000, 64})
    ->Args({20, 1000000, 384})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
}  // namespace robohop::bench
