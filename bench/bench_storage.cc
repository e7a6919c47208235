// Map file size and memory per node: writes and loads a synthetic map with
// real 320x180 RLE masks and 384-dim descriptors.
#include <filesystem>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "bench_common.h"
#include "robohop/storage/map_store.h"

namespace robohop::bench {
namespace {

void BM_SaveAndLoadMap(benchmark::State& state) {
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
  state.counters["peak_rss_bytes_per_node"] = PeakRssBytes() / static_cast<double>(map.NumNodes());
}
BENCHMARK(BM_SaveAndLoadMap)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace robohop::bench
