// libtorch DINO/DINOv2 and CLIP describers and the CLIP text encoder
// (describers.h, clip_text_encoder.h). All torch code of these lives here.
#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/models/describers.h"
#include "robohop/models/segment_inputs.h"
#include "robohop/models/torch_internal.h"
#include "robohop/models/torch_plugin.h"
#include "robohop/text/clip_tokenizer.h"

namespace robohop::models {
namespace {

using internal::CheckShape;
using internal::Forward;

Matrix ToMatrix(torch::Tensor t) {
  t = t.to(torch::kCPU).to(torch::kFloat32).contiguous();
  Require(t.dim() == 2, "model output is not a matrix");
  Matrix m(t.size(0), t.size(1));
  std::copy(t.data_ptr<float>(), t.data_ptr<float>() + t.numel(), m.data());
  return m;
}

torch::Tensor OutputTensor(const torch::jit::IValue& v, const ModelFolder& folder, const std::string& role) {
  if (v.isTensor()) return v.toTensor();
  if (v.isTuple() && !v.toTuple()->elements().empty() && v.toTuple()->elements()[0].isTensor())
    return v.toTuple()->elements()[0].toTensor();
  throw Error(folder.dir + ": " + role + " does not return a tensor");
}

// Runs `module` on `probe` and checks the output shape (wrong output shape
// on a probe input).
void Probe(torch::jit::Module& module, const torch::Tensor& probe, const std::vector<int64_t>& expected,
           const ModelFolder& folder, const std::string& role) {
  torch::Tensor out;
  try {
    out = OutputTensor(Forward(module, {probe}), folder, role);
  } catch (const Error& e) {
    throw Error(folder.dir + ": " + role + " fails on a probe input of the manifest's size: " + e.what());
  }
  CheckShape(out, expected, folder, "wrong output shape on a probe input: " + role + " output");
}

cv::Mat ResizeTo(const cv::Mat& image, int width, int height) {
  if (image.cols == width && image.rows == height) return image;
  cv::Mat out;
  const bool shrink = width < image.cols && height < image.rows;
  cv::resize(image, out, cv::Size(width, height), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

class DinoDescriber : public Describer {
 public:
  explicit DinoDescriber(const DescriberOptions& o)
      : folder_(OpenModelFolder(o.model_dir, fields::NameOf(o.method))), device_(internal::ResolveDevice(o.device)) {
    module_ = internal::LoadScript(folder_, "model", device_);
    grid_h_ = folder_.input_height / folder_.patch_size;
    grid_w_ = folder_.input_width / folder_.patch_size;
    Probe(module_, torch::zeros({1, 3, folder_.input_height, folder_.input_width}).to(device_),
          {1, grid_h_ * grid_w_, folder_.feature_dim}, folder_, "model");
    layer_ = folder_.manifest.value("layer", -1);
  }

  Matrix Describe(const cv::Mat& image, const std::vector<Segment>& segments,
                  const std::string& image_path) override {
    return DescribeFrame(image, cv::Mat(), segments, image_path);
  }

  // The model sees `source` (else `image`) resized once to its input; the
  // masks, at `image`'s size, are pooled on the patch grid.
  Matrix DescribeFrame(const cv::Mat& image, const cv::Mat& source, const std::vector<Segment>& segments,
                       const std::string& image_path) override {
    Require(!image.empty() && image.type() == CV_8UC3, image_path + ": expected a BGR 8-bit image");
    const Matrix features = PatchFeatures(ModelSource(image, source, image_path));
    return PoolPatchFeatures(PatchWeights(segments, image.size(), grid_h_, grid_w_), features);
  }

  // Dense patch features of the resized image, grid cells x D.
  Matrix PatchFeatures(const cv::Mat& image) {
    const cv::Mat input = ResizeTo(image, folder_.input_width, folder_.input_height);
    torch::Tensor out = OutputTensor(
        Forward(module_, {internal::ImageToTensor(input, folder_, device_)}), folder_, "model");
    CheckShape(out, {1, grid_h_ * grid_w_, folder_.feature_dim}, folder_, "model output");
    return ToMatrix(out[0]);
  }

  int Dim() const override { return folder_.feature_dim; }
  std::string Name() const override {
    return folder_.kind + ":" + folder_.name + ":" + std::to_string(layer_);
  }

 private:
  ModelFolder folder_;
  torch::Device device_;
  torch::jit::Module module_;
  int grid_h_ = 0, grid_w_ = 0, layer_ = -1;
};

class ClipDescriber : public Describer {
 public:
  explicit ClipDescriber(const DescriberOptions& o)
      : folder_(OpenModelFolder(o.model_dir, "clip")), device_(internal::ResolveDevice(o.device)) {
    module_ = internal::LoadScript(folder_, "image_encoder", device_);
    Probe(module_, torch::zeros({1, 3, folder_.input_height, folder_.input_width}).to(device_),
          {1, folder_.feature_dim}, folder_, "image_encoder");
    crop_.size = cv::Size(folder_.input_width, folder_.input_height);
    const auto& m = folder_.pixel_mean;
    crop_.fill = cv::Scalar(m[2], m[1], m[0]);
    crop_.padding = folder_.manifest.value("crop_padding", 0.1);
  }

  Matrix Describe(const cv::Mat& image, const std::vector<Segment>& segments,
                  const std::string& image_path) override {
    return DescribeFrame(image, cv::Mat(), segments, image_path);
  }

  // Each segment's crop is cut from `source` (else `image`), its mask and
  // box scaled from `image`'s size (SegmentCrop).
  Matrix DescribeFrame(const cv::Mat& image_bgr, const cv::Mat& source, const std::vector<Segment>& segments,
                       const std::string& image_path) override {
    Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3, image_path + ": expected a BGR 8-bit image");
    const cv::Mat& image = ModelSource(image_bgr, source, image_path);
    for (std::size_t s = 0; s < segments.size(); ++s)
      Require(segments[s].mask.width == image_bgr.cols && segments[s].mask.height == image_bgr.rows,
              image_path + ": segment " + std::to_string(s) + ": mask size differs from the image's");
    Matrix out(static_cast<Eigen::Index>(segments.size()), folder_.feature_dim);
    for (std::size_t first = 0; first < segments.size(); first += kBatch) {
      const std::size_t last = std::min(segments.size(), first + kBatch);
      std::vector<torch::Tensor> crops;
      for (std::size_t s = first; s < last; ++s)
        crops.push_back(internal::ImageToTensor(SegmentCrop(image, segments[s], crop_), folder_, torch::kCPU));
      torch::Tensor batch = torch::cat(crops, 0).to(device_);
      torch::Tensor emb = OutputTensor(Forward(module_, {batch}), folder_, "image_encoder");
      CheckShape(emb, {static_cast<int64_t>(last - first), folder_.feature_dim}, folder_,
                 "image_encoder output");
      out.middleRows(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(last - first)) = ToMatrix(emb);
    }
    NormalizeRows(out);
    return out;
  }

  int Dim() const override { return folder_.feature_dim; }
  std::string Name() const override { return "clip:" + folder_.name; }

 private:
  static constexpr std::size_t kBatch = 32;
  ModelFolder folder_;
  torch::Device device_;
  torch::jit::Module module_;
  CropOptions crop_;
};

class ClipTextEncoder : public TextEncoder {
 public:
  ClipTextEncoder(const std::string& dir, Device device)
      : folder_(OpenModelFolder(dir, "clip")),
        device_(internal::ResolveDevice(device)),
        tokenizer_(text::ClipTokenizer::FromVocabFile(folder_.File("vocab"))) {
    context_ = folder_.manifest.value("context_length", 77);
    Require(context_ >= 2 && context_ <= 4096, folder_.dir + ": \"context_length\" out of range");
    module_ = internal::LoadScript(folder_, "text_encoder", device_);
    Probe(module_, Tokens({"a photo"}), {1, folder_.feature_dim}, folder_, "text_encoder");
  }

  Matrix Encode(const std::vector<std::string>& texts) override {
    if (texts.empty()) return Matrix(0, folder_.feature_dim);
    torch::Tensor emb = OutputTensor(Forward(module_, {Tokens(texts)}), folder_, "text_encoder");
    CheckShape(emb, {static_cast<int64_t>(texts.size()), folder_.feature_dim}, folder_,
               "text_encoder output");
    Matrix out = ToMatrix(emb);
    NormalizeRows(out);
    return out;
  }
  int Dim() const override { return folder_.feature_dim; }

 private:
  torch::Tensor Tokens(const std::vector<std::string>& texts) const {
    torch::Tensor t = torch::zeros({static_cast<int64_t>(texts.size()), context_}, torch::kInt64);
    auto acc = t.accessor<int64_t, 2>();
    for (std::size_t i = 0; i < texts.size(); ++i) {
      const std::vector<int> ids = tokenizer_.Tokenize(texts[i], context_);
      for (int k = 0; k < context_; ++k) acc[static_cast<int64_t>(i)][k] = ids[k];
    }
    return t.to(device_);
  }

  ModelFolder folder_;
  torch::Device device_;
  text::ClipTokenizer tokenizer_;
  int context_ = 77;
  torch::jit::Module module_;
};

}  // namespace

namespace torch_backend {

std::unique_ptr<Describer> CreateDinoDescriber(const DescriberOptions& options) {
  Require(options.method == DescriberMethod::kDinov2 || options.method == DescriberMethod::kDino,
          std::string("CreateDinoDescriber: method must be dinov2 or dino, got '") + fields::NameOf(options.method) +
              "'");
  return std::make_unique<DinoDescriber>(options);
}

std::unique_ptr<Describer> CreateClipDescriber(const DescriberOptions& options) {
  return std::make_unique<ClipDescriber>(options);
}

std::unique_ptr<TextEncoder> CreateClipTextEncoder(const std::string& model_dir,
                                                   Device device) {
  return std::make_unique<ClipTextEncoder>(model_dir, device);
}

}  // namespace torch_backend
}  // namespace robohop::models
