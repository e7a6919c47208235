// Target: segmentation + description of a 320x180 frame on the classical
// pipeline at >= 20 frames/s (<= 50 ms), one thread.
#include <cstdio>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include "robohop/core/image_io.h"
#include <opencv2/imgproc.hpp>

#include "robohop/mapping/map_builder.h"
#include "robohop/simulation/demo_sequence.h"

namespace robohop::bench {
namespace {

// The Gardens Point frame the README's row names, or (when the data is not
// there) a rendered demo frame, which has other content and so another
// segment count and time: *fallback then says so, and the benchmark says it
// loudly (stderr, its label, and the counter gardens_point = 0 in --benchmark_format=json).
cv::Mat BenchFrame(std::string* fallback) {
  const std::string gp = std::string(ROBOHOP_SHARED_DIR) + "/data/gardens_point/day_left/Image050.jpg";
  cv::Mat image;
  fallback->clear();
  if (std::filesystem::exists(gp)) image = ReadImage(gp);
  if (image.empty()) {
    *fallback = "DEMO FRAME, NOT GARDENS POINT (" + gp + " not found or unreadable)";
    simulation::DemoSequenceOptions demo;
    demo.frames = 2;
    image = simulation::RenderDemoSequence(demo)[0];
  }
  cv::Mat small;
  cv::resize(image, small, cv::Size(320, 180), 0, 0, cv::INTER_AREA);
  return small;
}

void BM_SegmentAndDescribe320x180(benchmark::State& state) {
  std::string fallback;
  const cv::Mat frame = BenchFrame(&fallback);
  if (!fallback.empty()) {
    std::fprintf(stderr, "WARNING: BM_SegmentAndDescribe320x180 times a %s\n", fallback.c_str());
    state.SetLabel(fallback);
  }
  state.counters["gardens_point"] = fallback.empty() ? 1 : 0;
  FrameProcessor processor{MapBuildOptions{}};
  std::size_t segments = 0;
  for (auto _ : state) {
    FrameObservation obs = processor.ProcessImage(frame, "bench", frame.size());
    segments = obs.segments.size();
    benchmark::DoNotOptimize(obs.descriptors.data());
  }
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SegmentAndDescribe320x180)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace robohop::bench
