// Map file size and memory per node: writes and loads a synthetic map with
// real 320x180 RLE masks and 384-dim descriptors; the memory is this
// fixture's own peak growth, not the process's ru_maxrss.
#include <algorithm>
#include <filesystem>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "bench_common.h"
#include "robohop/cli/bench_measure.h"
#include "robohop/storage/map_store.h"

namespace robohop::bench {
namespace {

// peak_rss_bytes_per_node: how far this fixture alone raises the process's
// resident memory (the map with its masks, written and read back), per node:
// the kernel's peak mark is reset before it starts (cli/bench_measure.h, the
// same measure as `robohop bench`), so memory other benchmarks hold (cached
// maps) or held earlier does not count. peak_exact = 0: the mark could not
// be reset (no /proc/self/clear_refs) and the figure is a lower bound.
void BM_SaveAndLoadMap(benchmark::State& state) {
  namespace mem = cli::internal;
  mem::TrimHeap();
  const double rss_before = mem::CurrentRssBytes();
  const bool exact = mem::ResetPeakRss();
  const double peak_before = exact ? rss_before : mem::PeakRssBytes();
  SyntheticMapOptions o;
  o.frames = static_cast<int>(state.range(0)) / 50;
  o.nodes_per_frame = 50;
  TopologicalMap map = MakeSyntheticMap(o);
  // Give every node a realistic mask: a filled ellipse around its centroid.
  for (std::size_t i = 0; i < map.NumNodes(); ++i) {
    cv::Mat m = cv::Mat::zeros(o.height, o.width, CV_8UC1);
    cv::ellipse(m, cv::Point(int(map.nodes[i].x), int(map.nodes[i].y)), cv::Size(18, 12), 0, 0, 360,
                cv::Scalar(255), cv::FILLED);
    map.segments[i] = MakeSegment(EncodeMask(m));
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "robohop_bench_map.db").string();
  double bytes = 0;
  for (auto _ : state) {
    SaveNewMap(map, path);
    TopologicalMap back = LoadMap(path);
    benchmark::DoNotOptimize(back.nodes.data());
    bytes = static_cast<double>(std::filesystem::file_size(path));
  }
  std::filesystem::remove(path);
  state.counters["file_bytes_per_node"] = bytes / static_cast<double>(map.NumNodes());
  const double grown = std::max(0.0, mem::PeakRssBytes() - peak_before);
  state.counters["peak_rss_bytes_per_node"] = grown / static_cast<double>(map.NumNodes());
  state.counters["peak_exact"] = exact ? 1 : 0;
}
BENCHMARK(BM_SaveAndLoadMap)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace robohop::bench
