// SAM automatic mask generation on CPU: model time (the full-size SAM ViT-B
// prompt encoder + mask decoder with random weights, 1024 points = 32 x 32
// grid, batches of 16) against our own pre- and post-processing (resize /
// normalize / pad; low-res logit upsampling, IoU and stability filters,
// boxes, NMS, RLE, records) per frame. The image encoder is a stand-in that
// returns a fixed random embedding (not timed as "model" here).
// Model folder: tools/export/make_bench_sam.py (run with /usr/bin/python3 on
// first use; the benchmark reports an error when that python has no torch).
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "robohop/core/error.h"
#include "robohop/models/sam_segmenter.h"

namespace robohop::bench {
namespace {

namespace fs = std::filesystem;

std::string BenchSamFolder(std::string* why) {
  const fs::path dir = fs::temp_directory_path() / "robohop_bench_sam_vit_b_decoder";
  if (fs::exists(dir / "model.json")) return dir.string();
  const std::string cmd = std::string("/usr/bin/python3 ") + ROBOHOP_SOURCE_DIR +
                          "/tools/export/make_bench_sam.py " + dir.string() + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(dir / "model.json")) {
    *why = "could not write the benchmark SAM folder (needs /usr/bin/python3 with torch): " + cmd;
    return "";
  }
  return dir.string();
}

// range(0): 0 = SAM's default thresholds; 1 = every mask passes the IoU and
// stability filters (worst case for our post-processing: with random
// weights few masks pass the defaults). range(1): points per decoder batch
// (16 is faster than SAM's 64 on a CPU; the output does not depend on it).
void BM_SamAmgVitBDecoder1024Points(benchmark::State& state) {
  std::string why;
  const std::string folder = BenchSamFolder(&why);
  if (folder.empty()) {
    state.SkipWithError(why.c_str());
    return;
  }
  SegmenterOptions o;
  o.method = SegmenterMethod::kSam;
  o.model_dir = folder;
  o.sam.points_per_side = 32;
  o.sam.points_per_batch = static_cast<int>(state.range(1));
  if (state.range(0) == 1) {
    o.sam.pred_iou_thresh = 0;
    o.sam.stability_score_thresh = 0;
  }
  std::unique_ptr<models::SamGenerator> gen;
  try {
    gen = models::CreateSamGenerator(o);
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, 0, 255);
  double pre = 0, enc = 0, dec = 0, post = 0, masks = 0, decoded = 0;
  for (auto _ : state) {
    const auto records = gen->Generate(image);
    const models::SamTiming& t = gen->last_timing();
    pre += t.preprocess_ms;
    enc += t.encoder_ms;
    dec += t.decoder_ms;
    post += t.postprocess_ms;
    masks += static_cast<double>(records.size());
    decoded += t.masks_decoded;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["decoder_ms"] = dec / n;
  state.counters["stub_encoder_ms"] = enc / n;
  state.counters["ours_pre_ms"] = pre / n;
  state.counters["ours_post_ms"] = post / n;
  state.counters["ours_pct_of_model"] = 100.0 * (pre + post) / dec;
  state.counters["masks_out"] = masks / n;
  state.counters["masks_decoded"] = decoded / n;
}
BENCHMARK(BM_SamAmgVitBDecoder1024Points)
    ->Args({0, 16})
    ->Args({1, 16})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace robohop::bench
