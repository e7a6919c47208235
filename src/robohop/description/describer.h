// Segment descriptors h^0 behind one interface (RoboHop Sec. III-A: an
// l2-normalized descriptor aggregated from pixel-level features inside each
// mask). Built in: a classical descriptor (mask-pooled dense gradient
// orientation histograms in RootSIFT normalisation, plus colour statistics);
// import of precomputed per-segment descriptors from `.npy` files. Neural
// DINO/DINOv2/CLIP describers (libtorch) implement the same interface.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/device.h"
#include "robohop/core/fields.h"
#include "robohop/core/limits.h"
#include "robohop/core/matrix.h"
#include "robohop/core/types.h"

namespace robohop {

// The describers: classical (built in, stored as "classical-v1"),
// classical-illum (the same on a photometrically normalised image,
// "classical-illum-v1"; classical.h), npy (precomputed), the libtorch models
// dinov2, dino (dense patch features pooled in each mask) and clip (CLIP
// image embedding of each segment's masked crop) in robohop/models; and
// caller-descriptors, which no one chooses: a map's record of frames whose
// descriptors the caller gave (Python's MapBuilder.add_frame(descriptors=)),
// read back from maps and never run. (The name a describer stores in the
// map, Describer::Name(), is another thing: "classical-v1", "dinov2_vits14".)
enum class DescriberMethod { kClassical, kClassicalIllum, kNpy, kDinov2, kDino, kClip, kCallerDescriptors };
inline constexpr fields::EnumName<DescriberMethod> kDescriberMethodNames[] = {
    {DescriberMethod::kClassical, "classical"},
    {DescriberMethod::kClassicalIllum, "classical-illum"},
    {DescriberMethod::kNpy, "npy"},
    {DescriberMethod::kDinov2, "dinov2"},
    {DescriberMethod::kDino, "dino"},
    {DescriberMethod::kClip, "clip"},
    {DescriberMethod::kCallerDescriptors, "caller-descriptors", false}};
constexpr std::span<const fields::EnumName<DescriberMethod>> EnumNames(DescriberMethod) {
  return kDescriberMethodNames;
}
// dinov2, dino and clip: libtorch models with a model folder.
constexpr bool IsModelMethod(DescriberMethod m) {
  return m == DescriberMethod::kDinov2 || m == DescriberMethod::kDino || m == DescriberMethod::kClip;
}

struct DescriberOptions {
  DescriberMethod method = DescriberMethod::kClassical;
  // dinov2 / dino / clip: model folder (model.json + TorchScript files) and
  // the device the model runs on.
  std::string model_dir;
  Device device = Device::kCpu;
  // npy: folder with one `<image stem>.npy` per image, a float32/float64
  // array of shape (segments, dim) in the same order as the segments.
  std::string descriptors_dir;

  // The fields, once (core/fields.h); aliases are the names the CLI and
  // Python knew them by before (--descriptor, --describer-model,
  // --descriptors). `device` has none: the front ends' --device / device=
  // sets the segmenter's, the describer's and CLIP's at once.
  template <class V>
  void Describe(V& v) {
    v(method, {.name = "method", .doc = "describer: classical (built in), classical-illum (its colour from a "
                                        "photometrically normalised image), npy (precomputed), or the libtorch "
                                        "models dinov2, dino, clip",
               .alias = "descriptor"});
    v(model_dir, {.name = "model_dir",
                  .doc = "dinov2/dino/clip: model folder (model.json + TorchScript, tools/export/)",
                  .alias = "describer_model"});
    v(device, {.name = "device", .doc = "dinov2/dino/clip: the device the model runs on"});
    v(descriptors_dir, {.name = "descriptors_dir", .doc = "npy: folder of <image stem>.npy per-segment descriptors",
                        .alias = "descriptors"});
  }
  // The declared choices (Describe), then: the models need model_dir, npy
  // descriptors_dir. Says which field broke which rule.
  bool IsValid(std::string* error) const;
};

class Describer {
 public:
  virtual ~Describer() = default;
  // One row per segment, each l2-normalized. `image_path` identifies the
  // image for importers. Throws robohop::Error on bad input.
  virtual Matrix Describe(const cv::Mat& image_bgr, const std::vector<Segment>& segments,
                          const std::string& image_path) = 0;
  // The same, given also the frame as it came (`source_bgr`: the view of
  // `image_bgr` before it was resized to the processing size, any size with
  // about its aspect ratio; empty: none). The neural describers resize
  // `source_bgr` straight to their model's input size, so the model sees
  // the frame's own detail and not the processing-size image stretched back
  // up (issue 31); masks stay at `image_bgr`'s size. The others describe
  // `image_bgr`, as Describe (the default).
  virtual Matrix DescribeFrame(const cv::Mat& image_bgr, const cv::Mat& source_bgr,
                               const std::vector<Segment>& segments, const std::string& image_path) {
    (void)source_bgr;
    return Describe(image_bgr, segments, image_path);
  }
  // Descriptor dimension (0 when only known after the first Describe call).
  virtual int Dim() const = 0;
  // Stable name stored in the map, e.g. "classical-v1"; maps built with
  // different describers are not comparable.
  virtual std::string Name() const = 0;
};

std::unique_ptr<Describer> CreateDescriber(const DescriberOptions& options);

// Reads a 2-D float32/float64 little-endian C-order .npy array. Throws
// robohop::Error naming the file when it is not such an array, when the
// shape's byte size (overflow-checked) exceeds the file's data, or when it
// holds more than limits.max_npy_values values; all checked before
// allocating.
Matrix ReadNpy(const std::string& path, const InputLimits& limits = {});
// Writes a 2-D float32 .npy array.
void WriteNpy(const std::string& path, const Matrix& m);

}  // namespace robohop
