// Keypoint association costs at the default processing size (320 x 240):
// detection per image and verified matching per frame pair, for SIFT and
// ORB (1000 keypoints at most). No target: reported beside the pipeline's
// other per-frame costs (README, keypoint association). One thread.
#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include "robohop/keypoints/keypoints.h"
#include "robohop/keypoints/test_scenes.h"

namespace robohop::bench {
namespace {

keypoints::KeypointOptions Method(int which) {
  keypoints::KeypointOptions o;
  using keypoints::KeypointMethod;
  o.method = which == 0 ? KeypointMethod::kSift : which == 1 ? KeypointMethod::kRootSift : KeypointMethod::kOrb;
  return o;
}

void BM_DetectKeypoints(benchmark::State& state) {
  cv::setNumThreads(1);
  const keypoints::KeypointOptions o = Method(static_cast<int>(state.range(0)));
  const cv::Mat image = keypoints::testing::View(keypoints::testing::Texture(480, 240, 1, 1500), 0, 320);
  std::size_t n = 0;
  for (auto _ : state) n = keypoints::Detect(image, {}, o).size();
  state.SetLabel(fields::NameOf(o.method));
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_DetectKeypoints)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_MatchFrames(benchmark::State& state) {
  cv::setNumThreads(1);
  const keypoints::KeypointOptions o = Method(static_cast<int>(state.range(0)));
  const cv::Mat scene = keypoints::testing::Texture(480, 240, 1, 1500);
  const FrameKeypoints a = keypoints::Detect(keypoints::testing::View(scene, 0, 320), {}, o);
  const FrameKeypoints b = keypoints::Detect(keypoints::testing::View(scene, 40, 320), {}, o);
  std::size_t verified = 0;
  for (auto _ : state) verified = keypoints::MatchFrames(a, b, o).matches.size();
  state.SetLabel(fields::NameOf(o.method));
  state.counters["keypoints"] = static_cast<double>(a.size());
  state.counters["verified"] = static_cast<double>(verified);
}
BENCHMARK(BM_MatchFrames)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
