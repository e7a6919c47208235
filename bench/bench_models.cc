// Neural describers: model time vs our own pre/post-processing per frame
// (target: ours < 10% of the model's), on full-size architectures with
// random weights (tools/export/make_bench_models.py, run with
// /usr/bin/python3 on first use into $TMPDIR/robohop_bench_models):
//  - DINOv2 ViT-S/14 at 224x224, a 320x240 frame with 50 segments: model =
//    forward; ours = resize + tensor conversion + patch weights of the 50
//    masks + pooling + normalization;
//  - CLIP ViT-B/32 image encoder, 16 segments of a frame: model = forward on
//    the batch of 16 crops; ours = 16 masked padded crops + tensors + batch;
//  - CLIP text encoder, one query: model = forward; ours = BPE tokenization
//    + token tensor.
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/rle.h"
#include "robohop/models/describers.h"
#include "robohop/models/segment_inputs.h"
#include "robohop/models/torch_internal.h"
#include "robohop/text/clip_tokenizer.h"

namespace robohop::bench {
namespace {

namespace fs = std::filesystem;
using namespace robohop::models;

std::string BenchModels(std::string* why) {
  const fs::path dir = fs::temp_directory_path() / "robohop_bench_models";
  if (fs::exists(dir / "clip_vitb32_random" / "model.json")) return dir.string();
  const std::string cmd = std::string("/usr/bin/python3 ") + ROBOHOP_SOURCE_DIR +
                          "/tools/export/make_bench_models.py " + dir.string() + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(dir / "clip_vitb32_random" / "model.json")) {
    *why = "could not write the benchmark models (needs /usr/bin/python3 with torch): " + cmd;
    return "";
  }
  return dir.string();
}

struct Frame {
  cv::Mat image;
  std::vector<Segment> segments;
};

const Frame& TestFrame() {
  static const Frame frame = [] {
    Frame f;
    f.image = cv::Mat(240, 320, CV_8UC3);
    cv::randu(f.image, 0, 255);
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> x(0, 319), y(0, 239), r(8, 40);
    for (int i = 0; i < 50; ++i) {
      cv::Mat m = cv::Mat::zeros(f.image.size(), CV_8U);
      cv::ellipse(m, {x(rng), y(rng)}, {r(rng), r(rng)}, 0, 0, 360, 255, cv::FILLED);
      f.segments.push_back(MakeSegment(EncodeMask(m)));
    }
    return f;
  }();
  return frame;
}

#define ROBOHOP_BENCH_FOLDER(var, sub, kind)           \
  std::string why_;                                    \
  const std::string root_ = BenchModels(&why_);        \
  if (root_.empty()) {                                 \
    state.SkipWithError(why_.c_str());                 \
    return;                                            \
  }                                                    \
  const ModelFolder var = OpenModelFolder(root_ + "/" sub, kind)

void BM_DinoV2S14_Model(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "dinov2_vits14_random", "dinov2");
  torch::jit::Module m = internal::LoadScript(folder, "model", torch::kCPU);
  const torch::Tensor x = torch::randn({1, 3, 224, 224});
  for (int w = 0; w < 3; ++w) internal::Forward(m, {x});  // TorchScript profiling runs
  for (auto _ : state) benchmark::DoNotOptimize(internal::Forward(m, {x}).toTensor().data_ptr());
}
BENCHMARK(BM_DinoV2S14_Model)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DinoV2S14_Ours(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "dinov2_vits14_random", "dinov2");
  const Frame& f = TestFrame();
  const torch::Tensor out = torch::randn({1, 256, 384});
  for (auto _ : state) {
    cv::Mat input;
    cv::resize(f.image, input, {224, 224}, 0, 0, cv::INTER_AREA);
    benchmark::DoNotOptimize(internal::ImageToTensor(input, folder, torch::kCPU).data_ptr());
    const torch::Tensor t = out[0].contiguous();
    const Matrix features = Eigen::Map<const Matrix>(t.data_ptr<float>(), 256, 384);
    const Matrix pooled = PoolPatchFeatures(PatchWeights(f.segments, f.image.size(), 16, 16), features);
    benchmark::DoNotOptimize(pooled.data());
  }
  state.counters["segments"] = static_cast<double>(f.segments.size());
}
BENCHMARK(BM_DinoV2S14_Ours)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DinoV2S14_Describe(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "dinov2_vits14_random", "dinov2");
  DescriberOptions o;
  o.method = DescriberMethod::kDinov2;
  o.model_dir = folder.dir;
  auto d = CreateDinoDescriber(o);
  const Frame& f = TestFrame();
  for (int w = 0; w < 2; ++w) d->Describe(f.image, f.segments, "");
  for (auto _ : state) benchmark::DoNotOptimize(d->Describe(f.image, f.segments, "").data());
}
BENCHMARK(BM_DinoV2S14_Describe)->Unit(benchmark::kMillisecond)->UseRealTime();

constexpr int kClipSegments = 16;

void BM_ClipB32Image_Model(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "clip_vitb32_random", "clip");
  torch::jit::Module m = internal::LoadScript(folder, "image_encoder", torch::kCPU);
  const torch::Tensor x = torch::randn({kClipSegments, 3, 224, 224});
  for (int w = 0; w < 3; ++w) internal::Forward(m, {x});
  for (auto _ : state) benchmark::DoNotOptimize(internal::Forward(m, {x}).toTensor().data_ptr());
  state.counters["segments"] = kClipSegments;
}
BENCHMARK(BM_ClipB32Image_Model)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClipB32Image_Ours(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "clip_vitb32_random", "clip");
  const Frame& f = TestFrame();
  CropOptions crop;
  crop.size = {224, 224};
  crop.fill = cv::Scalar(folder.pixel_mean[2], folder.pixel_mean[1], folder.pixel_mean[0]);
  for (auto _ : state) {
    std::vector<torch::Tensor> crops;
    for (int s = 0; s < kClipSegments; ++s)
      crops.push_back(internal::ImageToTensor(SegmentCrop(f.image, f.segments[s], crop), folder, torch::kCPU));
    benchmark::DoNotOptimize(torch::cat(crops, 0).data_ptr());
  }
  state.counters["segments"] = kClipSegments;
}
BENCHMARK(BM_ClipB32Image_Ours)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClipB32Text_Model(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "clip_vitb32_random", "clip");
  torch::jit::Module m = internal::LoadScript(folder, "text_encoder", torch::kCPU);
  torch::Tensor tokens = torch::zeros({1, 77}, torch::kInt64);
  tokens[0][0] = 49406;
  tokens[0][1] = 320;
  tokens[0][2] = 49407;
  for (int w = 0; w < 3; ++w) internal::Forward(m, {tokens});
  for (auto _ : state) benchmark::DoNotOptimize(internal::Forward(m, {tokens}).toTensor().data_ptr());
}
BENCHMARK(BM_ClipB32Text_Model)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ClipB32Text_Ours(benchmark::State& state) {
  ROBOHOP_BENCH_FOLDER(folder, "clip_vitb32_random", "clip");
  const auto tok = text::ClipTokenizer::FromVocabFile(folder.File("vocab"));
  for (auto _ : state) {
    const std::vector<int> ids = tok.Tokenize("the closest available seat to the coffee shop");
    torch::Tensor t = torch::zeros({1, 77}, torch::kInt64);
    auto acc = t.accessor<int64_t, 2>();
    for (int k = 0; k < 77; ++k) acc[0][k] = ids[k];
    benchmark::DoNotOptimize(t.data_ptr());
  }
}
BENCHMARK(BM_ClipB32Text_Ours)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace robohop::bench
