// FastSAM (YOLOv8-seg TorchScript) through libtorch (segmenters.h).
#include <torch/script.h>

#include "robohop/core/error.h"
#include "robohop/models/fastsam_decode.h"
#include "robohop/models/segment_inputs.h"
#include "robohop/models/segmenters.h"
#include "robohop/models/torch_internal.h"
#include "robohop/models/torch_plugin.h"

namespace robohop::models {
namespace {

class TorchFastSamSegmenter : public Segmenter {
 public:
  explicit TorchFastSamSegmenter(const SegmenterOptions& options)
      : options_(options.fastsam), min_area_fraction_(options.min_area_fraction) {
    fastsam::CheckFastSamOptions(options_);
    folder_ = OpenModelFolder(options.model_dir, "fastsam");
    device_ = internal::ResolveDevice(options.device);
    size_ = folder_.input_height;
    Require(folder_.input_width == size_ && size_ % 32 == 0 && size_ >= 32,
            folder_.dir + ": FastSAM input_size must be square and a multiple of 32");
    Require(options_.image_size == size_,
            "segmenter.fastsam.image_size " + std::to_string(options_.image_size) +
                " differs from the input_size " + std::to_string(size_) + " of " + folder_.dir +
                " (TorchScript exports are fixed-size: pass " + std::to_string(size_) +
                " or re-export with --imgsz " + std::to_string(options_.image_size) + ")");
    num_classes_ = folder_.manifest.value("num_classes", 1);
    num_masks_ = folder_.manifest.value("num_masks", 32);
    Require(num_classes_ == 1, folder_.dir + ": FastSAM has one class (\"num_classes\": 1)");
    module_ = internal::LoadScript(folder_, "model", device_);
    Run(torch::zeros({1, 3, size_, size_}).to(device_), /*probe=*/true);
  }

  std::string Name() const override { return "fastsam"; }

  std::vector<robohop::Segment> Segment(const cv::Mat& image_bgr,
                                        const std::string& image_path) override {
    return SegmentFrame(image_bgr, cv::Mat(), image_path);
  }

  // Masks at `image_bgr`'s size; the network sees `source` (else the image)
  // resized once into the letterbox.
  std::vector<robohop::Segment> SegmentFrame(const cv::Mat& image_bgr, const cv::Mat& source,
                                             const std::string& image_path) override {
    Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3,
            "fastsam: image '" + image_path + "' must be a non-empty 8-bit BGR image");
    const int h = image_bgr.rows, w = image_bgr.cols;
    const fastsam::Letterbox lb = fastsam::ComputeLetterbox(h, w, size_);
    const cv::Mat boxed = fastsam::ApplyLetterbox(ModelSource(image_bgr, source, image_path), lb);
    auto [preds, protos] = Run(internal::ImageToTensor(boxed, folder_, device_), false);
    std::vector<robohop::Segment> segments = fastsam::DecodeSegments(
        preds.data_ptr<float>(), static_cast<int>(preds.size(1)), static_cast<int>(preds.size(2)),
        protos.data_ptr<float>(), num_masks_, static_cast<int>(protos.size(2)),
        static_cast<int>(protos.size(3)), lb, h, w, options_);
    DropSmallSegments(segments, h, w, min_area_fraction_);
    return segments;
  }

 private:
  // (preds [1, 4+nc+nm, N], protos [1, nm, S/4, S/4]) on the CPU, float.
  std::pair<torch::Tensor, torch::Tensor> Run(const torch::Tensor& input, bool probe) {
    const std::string when = probe ? " (probe)" : "";
    torch::jit::IValue out = internal::Forward(module_, {input});
    Require(out.isTuple() && out.toTuple()->elements().size() == 2,
            folder_.dir + ": model must return (preds, protos) as ultralytics' YOLOv8-seg "
                          "TorchScript export" + when);
    const auto& e = out.toTuple()->elements();
    torch::jit::IValue protos_value = e[1];
    // Non-export-mode output: (preds, (x, mask coefficients, protos)).
    if (protos_value.isTuple() && !protos_value.toTuple()->elements().empty())
      protos_value = protos_value.toTuple()->elements().back();
    Require(e[0].isTensor() && protos_value.isTensor(),
            folder_.dir + ": model outputs must be tensors" + when);
    torch::Tensor preds = e[0].toTensor(), protos = protos_value.toTensor();
    internal::CheckShape(preds, {1, 4 + num_classes_ + num_masks_, -1}, folder_,
                         "model preds" + when);
    internal::CheckShape(protos, {1, num_masks_, size_ / 4, size_ / 4}, folder_,
                         "model protos" + when);
    return {preds.to(torch::kCPU, torch::kFloat32).contiguous(),
            protos.to(torch::kCPU, torch::kFloat32).contiguous()};
  }

  FastSamOptions options_;
  double min_area_fraction_;
  ModelFolder folder_;
  torch::Device device_{torch::kCPU};
  torch::jit::Module module_;
  int size_ = 640, num_classes_ = 1, num_masks_ = 32;
};

}  // namespace

namespace torch_backend {

std::unique_ptr<Segmenter> CreateFastSamSegmenter(const SegmenterOptions& options) {
  return std::make_unique<TorchFastSamSegmenter>(options);
}

}  // namespace torch_backend
}  // namespace robohop::models
