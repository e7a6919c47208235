// SAM automatic mask generation through libtorch (sam_segmenter.h).
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <torch/script.h>

#include "robohop/core/error.h"
#include "robohop/models/sam_segmenter.h"
#include "robohop/models/segment_inputs.h"
#include "robohop/models/segmenters.h"
#include "robohop/models/torch_internal.h"
#include "robohop/models/torch_plugin.h"

namespace robohop::models {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::pair<torch::Tensor, torch::Tensor> DecoderOutputs(const torch::jit::IValue& out,
                                                       const ModelFolder& folder) {
  Require(out.isTuple() && out.toTuple()->elements().size() >= 2 &&
              out.toTuple()->elements()[0].isTensor() && out.toTuple()->elements()[1].isTensor(),
          folder.dir + ": prompt_decoder must return (low-res mask logits, iou_predictions)");
  const auto& e = out.toTuple()->elements();
  return {e[0].toTensor(), e[1].toTensor()};
}

class TorchSamGenerator : public SamGenerator {
 public:
  explicit TorchSamGenerator(const SegmenterOptions& options)
      : options_(options.sam), min_area_fraction_(options.min_area_fraction) {
    sam::CheckSamOptions(options_);
    folder_ = OpenModelFolder(options.model_dir, "sam");
    device_ = internal::ResolveDevice(options.device);
    Require(folder_.input_height == folder_.input_width && folder_.input_height >= 16,
            folder_.dir + ": SAM input_size must be square, e.g. [1024, 1024]");
    encoder_size_ = folder_.input_height;
    const int dim = folder_.feature_dim > 0 ? folder_.feature_dim : 256;
    embed_shape_ = {1, dim, encoder_size_ / 16, encoder_size_ / 16};
    decoder_batch_ = folder_.manifest.value("decoder_batch", 0);
    Require(decoder_batch_ >= 0, folder_.dir + ": \"decoder_batch\" must be >= 0");
    encoder_ = internal::LoadScript(folder_, "image_encoder", device_);
    decoder_ = internal::LoadScript(folder_, "prompt_decoder", device_);
    ProbeDecoder();
  }

  std::string Name() const override { return "sam"; }
  const SamTiming& last_timing() const override { return timing_; }

  std::vector<robohop::Segment> Segment(const cv::Mat& image_bgr,
                                        const std::string& image_path) override {
    return SegmentFrame(image_bgr, cv::Mat(), image_path);
  }

  std::vector<robohop::Segment> SegmentFrame(const cv::Mat& image_bgr, const cv::Mat& source,
                                             const std::string& image_path) override {
    Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3,
            "sam: image '" + image_path + "' must be a non-empty 8-bit BGR image");
    std::vector<robohop::Segment> segments =
        sam::RecordsToSegments(GenerateFrom(image_bgr, ModelSource(image_bgr, source, image_path)));
    DropSmallSegments(segments, image_bgr.rows, image_bgr.cols, min_area_fraction_);
    return segments;
  }

  std::vector<sam::SamMaskRecord> Generate(const cv::Mat& image_bgr) override {
    return GenerateFrom(image_bgr, image_bgr);
  }

 private:
  // Masks at `image_bgr`'s size; the encoder sees each crop cut from
  // `source` (the same view at any size) and resized once to its input.
  std::vector<sam::SamMaskRecord> GenerateFrom(const cv::Mat& image_bgr, const cv::Mat& source) {
    Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3,
            "sam: expected a non-empty 8-bit BGR image");
    timing_ = SamTiming{};
    const int h = image_bgr.rows, w = image_bgr.cols;
    const auto t_plan = Clock::now();
    const std::vector<sam::CropPlan> plans = sam::PlanCrops(h, w, options_, encoder_size_);
    timing_.postprocess_ms += Ms(t_plan, Clock::now());  // the points grid
    std::vector<sam::MaskCandidate> candidates;
    for (const sam::CropPlan& plan : plans) {
      auto t0 = Clock::now();
      const torch::Tensor input = Preprocess(source, plan, h, w);
      auto t1 = Clock::now();
      torch::Tensor embed = internal::Forward(encoder_, {input}).toTensor();
      internal::CheckShape(embed, embed_shape_, folder_, "image_encoder output");
      auto t2 = Clock::now();
      timing_.preprocess_ms += Ms(t0, t1);
      timing_.encoder_ms += Ms(t1, t2);
      ++timing_.crops;
      sam::CropAccumulator acc(options_, plan, h, w, low_res_, encoder_size_);
      DecodeCrop(embed, plan, acc);
      auto t3 = Clock::now();
      std::vector<sam::MaskCandidate> kept = acc.Finish();
      for (auto& c : kept) candidates.push_back(std::move(c));
      timing_.postprocess_ms += Ms(t3, Clock::now());
    }
    auto t4 = Clock::now();
    std::vector<sam::SamMaskRecord> records =
        sam::MergeCrops(std::move(candidates), static_cast<int>(plans.size()), options_, h, w);
    timing_.postprocess_ms += Ms(t4, Clock::now());
    return records;
  }

  // The crop box is in the coordinates of an h x w image; `bgr` may be
  // another size (the frame as it came): the box is scaled to it.
  torch::Tensor Preprocess(const cv::Mat& bgr, const sam::CropPlan& plan, int h, int w) {
    const sam::BoxXyxy& c = plan.crop_box;
    cv::Rect box(c.x0, c.y0, c.x1 - c.x0, c.y1 - c.y0);
    if (bgr.cols != w || bgr.rows != h) {
      auto scale = [](int v, int from, int to) {
        return static_cast<int>(std::lround(static_cast<double>(v) * to / from));
      };
      const int x0 = scale(c.x0, w, bgr.cols), x1 = std::max(x0 + 1, scale(c.x1, w, bgr.cols));
      const int y0 = scale(c.y0, h, bgr.rows), y1 = std::max(y0 + 1, scale(c.y1, h, bgr.rows));
      box = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, bgr.cols, bgr.rows);
      Require(box.area() > 0, "sam: a crop box outside the frame");
    }
    const cv::Mat crop = bgr(box);
    const int rh = plan.resized[0], rw = plan.resized[1];
    cv::Mat resized;
    const bool shrink = rw < crop.cols || rh < crop.rows;
    cv::resize(crop, resized, cv::Size(rw, rh), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
    const int s = encoder_size_;
    torch::Tensor input = torch::zeros({1, 3, s, s}, torch::kFloat32);
    float* dst = input.data_ptr<float>();
    const std::size_t plane = static_cast<std::size_t>(s) * s;
    float scale[3], bias[3];
    for (int ch = 0; ch < 3; ++ch) {  // RGB channel ch
      scale[ch] = 1.f / folder_.pixel_std[ch];
      bias[ch] = -folder_.pixel_mean[ch] / folder_.pixel_std[ch];
    }
    for (int y = 0; y < rh; ++y) {
      const std::uint8_t* row = resized.ptr<std::uint8_t>(y);
      float* r = dst + static_cast<std::size_t>(y) * s;
      float* g = r + plane;
      float* b = g + plane;
      for (int x = 0; x < rw; ++x) {
        r[x] = row[3 * x + 2] * scale[0] + bias[0];
        g[x] = row[3 * x + 1] * scale[1] + bias[1];
        b[x] = row[3 * x + 0] * scale[2] + bias[2];
      }
    }
    return input.to(device_);
  }

  void DecodeCrop(const torch::Tensor& embed, const sam::CropPlan& plan,
                  sam::CropAccumulator& acc) {
    const int ch = plan.crop_box.y1 - plan.crop_box.y0, cw = plan.crop_box.x1 - plan.crop_box.x0;
    const int n = static_cast<int>(plan.points.size());
    const int step = decoder_batch_ > 0 ? decoder_batch_ : options_.points_per_batch;
    for (int start = 0; start < n; start += step) {
      auto t0 = Clock::now();
      const int count = std::min(step, n - start);
      const int sent = decoder_batch_ > 0 ? decoder_batch_ : count;
      torch::Tensor coords = torch::empty({sent, 1, 2}, torch::kFloat32);
      float* p = coords.data_ptr<float>();
      for (int i = 0; i < sent; ++i) {
        const sam::Point2 q = sam::ApplyCoords(plan.points[start + std::min(i, count - 1)], ch, cw,
                                               encoder_size_);
        p[2 * i] = static_cast<float>(q.x);
        p[2 * i + 1] = static_cast<float>(q.y);
      }
      torch::Tensor labels = torch::ones({sent, 1}, torch::kFloat32);
      auto [masks, iou] = DecoderOutputs(
          internal::Forward(decoder_, {embed, coords.to(device_), labels.to(device_)}), folder_);
      internal::CheckShape(masks, {sent, 3, low_res_, low_res_}, folder_,
                           "prompt_decoder low-res masks");
      internal::CheckShape(iou, {sent, 3}, folder_, "prompt_decoder iou_predictions");
      masks = masks.to(torch::kCPU, torch::kFloat32).contiguous();
      iou = iou.to(torch::kCPU, torch::kFloat32).contiguous();
      auto t1 = Clock::now();
      acc.AddBatch(masks.data_ptr<float>(), iou.data_ptr<float>(), count, 3,
                   plan.points.data() + start);
      auto t2 = Clock::now();
      timing_.decoder_ms += Ms(t0, t1);
      timing_.postprocess_ms += Ms(t1, t2);
      ++timing_.decoder_calls;
      timing_.masks_decoded += count * 3;
    }
  }

  void ProbeDecoder() {
    const int b = decoder_batch_ > 0 ? decoder_batch_ : 2;
    torch::Tensor embed = torch::zeros(embed_shape_, torch::kFloat32).to(device_);
    torch::Tensor coords = torch::full({b, 1, 2}, encoder_size_ / 2.0f).to(device_);
    torch::Tensor labels = torch::ones({b, 1}).to(device_);
    torch::jit::IValue out;
    try {
      out = internal::Forward(decoder_, {embed, coords, labels});
    } catch (const Error& e) {
      throw Error(folder_.dir + ": prompt_decoder fails on a probe (embeddings " +
                  std::to_string(embed_shape_[1]) + "x" + std::to_string(embed_shape_[2]) + "x" +
                  std::to_string(embed_shape_[3]) + ", " + std::to_string(b) +
                  " points): " + e.what());
    }
    auto [masks, iou] = DecoderOutputs(out, folder_);
    internal::CheckShape(masks, {b, 3, -1, -1}, folder_, "prompt_decoder low-res masks (probe)");
    Require(masks.size(2) == masks.size(3) && masks.size(2) >= 4,
            folder_.dir + ": prompt_decoder low-res masks must be square");
    low_res_ = static_cast<int>(masks.size(2));
    internal::CheckShape(iou, {b, 3}, folder_, "prompt_decoder iou_predictions (probe)");
  }

  SamOptions options_;
  double min_area_fraction_;
  ModelFolder folder_;
  torch::Device device_{torch::kCPU};
  torch::jit::Module encoder_, decoder_;
  int encoder_size_ = 1024, low_res_ = 256, decoder_batch_ = 0;
  std::vector<int64_t> embed_shape_;
  SamTiming timing_;
};

}  // namespace

namespace torch_backend {

std::unique_ptr<SamGenerator> CreateSamGenerator(const SegmenterOptions& options) {
  return std::make_unique<TorchSamGenerator>(options);
}

std::unique_ptr<Segmenter> CreateSamSegmenter(const SegmenterOptions& options) {
  return CreateSamGenerator(options);
}

}  // namespace torch_backend
}  // namespace robohop::models
