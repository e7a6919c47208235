// Import of SAM / FastSAM automatic-mask-generator output in COCO-RLE form.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/segmentation/segmenters_internal.h"

namespace robohop {
namespace {
using nlohmann::json;

RleMask ParseRle(const json& record, const std::string& what, const InputLimits& limits) {
  Require(record.is_object(), what + ": expected a JSON object (a SAM mask record)");
  const auto seg = record.find("segmentation");
  Require(seg != record.end() && seg->is_object(),
          what + ": missing object \"segmentation\" (expected SAM coco_rle output)");
  const auto size = seg->find("size");
  Require(size != seg->end() && size->is_array() && size->size() == 2 &&
              (*size)[0].is_number_integer() && (*size)[1].is_number_integer(),
          what + ": \"segmentation.size\" must be [height, width]");
  RleMask rle;
  const long long h = (*size)[0].get<long long>(), w = (*size)[1].get<long long>();
  Require(h > 0 && w > 0 && h <= 1 << 16 && w <= 1 << 16,
          what + ": \"segmentation.size\" out of range: [" + std::to_string(h) + ", " +
              std::to_string(w) + "]");
  rle.height = static_cast<int>(h);
  rle.width = static_cast<int>(w);
  const auto counts = seg->find("counts");
  Require(counts != seg->end(), what + ": missing \"segmentation.counts\"");
  if (counts->is_string()) {
    try {
      rle.counts = DecompressCounts(counts->get<std::string>());
    } catch (const Error& e) {
      throw Error(what + ": bad \"segmentation.counts\": " + e.what());
    }
  } else if (counts->is_array()) {
    rle.counts.reserve(counts->size());
    for (const json& c : *counts) {
      Require(c.is_number_integer() && c.get<long long>() >= 0 &&
                  c.get<long long>() <= 0xffffffffLL,
              what + ": \"segmentation.counts\" list must hold non-negative integers");
      rle.counts.push_back(static_cast<std::uint32_t>(c.get<long long>()));
    }
  } else {
    throw Error(what + ": \"segmentation.counts\" must be a string or a list of integers");
  }
  ValidateRle(rle, what, limits);  // before anything is decoded
  return rle;
}

// Whether a mask of mh x mw has the aspect ratio of an image of h x w, up to
// the rounding of resizing one side (a pixel at the image's scale).
bool SameAspect(long long mh, long long mw, long long h, long long w) {
  return std::llabs(mh * w - h * mw) <= mw || std::llabs(mw * h - w * mh) <= mh;
}

float OptionalScore(const json& record, const char* key, const std::string& what) {
  const auto it = record.find(key);
  if (it == record.end() || it->is_null()) return 0.f;
  Require(it->is_number(), what + ": \"" + key + "\" must be a number");
  return it->get<float>();
}

}  // namespace

std::vector<Segment> ReadCocoRleMasks(const std::string& json_path, int height, int width,
                                      const InputLimits& limits) {
  RequireValid(limits, "coco-rle: '" + json_path + "'");
  Require(height > 0 && width > 0, "coco-rle: image size must be positive for '" + json_path + "'");
  std::error_code ec;
  Require(std::filesystem::is_regular_file(json_path, ec),
          "coco-rle: masks file '" + json_path + "' does not exist");
  const std::uintmax_t bytes = std::filesystem::file_size(json_path, ec);
  Require(!ec && bytes <= static_cast<std::uintmax_t>(limits.max_json_bytes),
          "coco-rle: masks file '" + json_path + "' has " + std::to_string(bytes) +
              " bytes, more than the limit of " + std::to_string(limits.max_json_bytes) +
              " (InputLimits.max_json_bytes)");
  std::ifstream in(json_path, std::ios::binary);
  Require(static_cast<bool>(in), "coco-rle: cannot open masks file '" + json_path + "'");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    throw Error("coco-rle: '" + json_path + "' is not valid JSON: " + e.what());
  }
  const json* records = &doc;
  if (doc.is_object()) {
    const auto it = doc.find("annotations");
    Require(it != doc.end(),
            "coco-rle: '" + json_path +
                "' is a JSON object without \"annotations\"; expected an array of SAM mask "
                "records");
    records = &*it;
  }
  Require(records->is_array(), "coco-rle: '" + json_path +
                                   "' must hold a JSON array of SAM mask records");
  std::vector<Segment> out;
  out.reserve(records->size());
  for (std::size_t i = 0; i < records->size(); ++i) {
    const std::string what = "coco-rle: '" + json_path + "' record " + std::to_string(i);
    const json& record = (*records)[i];
    RleMask rle = ParseRle(record, what, limits);
    if (rle.height != height || rle.width != width) {
      Require(SameAspect(rle.height, rle.width, height, width),
              what + ": mask size " + std::to_string(rle.height) + "x" +
                  std::to_string(rle.width) + " (height x width) has another aspect ratio than "
                  "the image's " + std::to_string(height) + "x" + std::to_string(width) +
                  "; masks are only scaled, not stretched");
      cv::Mat resized;
      cv::resize(DecodeMask(rle), resized, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
      rle = EncodeMask(resized);
    }
    Segment s = MakeSegment(std::move(rle));
    s.predicted_iou = OptionalScore(record, "predicted_iou", what);
    s.stability_score = OptionalScore(record, "stability_score", what);
    out.push_back(std::move(s));
  }
  return out;
}

namespace internal {
namespace {

class CocoRleSegmenter : public Segmenter {
 public:
  explicit CocoRleSegmenter(const SegmenterOptions& options) : options_(options) {}

  std::vector<robohop::Segment> Segment(const cv::Mat& image_bgr,
                                        const std::string& image_path) override {
    Require(!image_bgr.empty(), "coco-rle: image '" + image_path + "' is empty");
    const std::string stem = std::filesystem::path(image_path).stem().string();
    Require(!stem.empty(), "coco-rle: image path '" + image_path + "' has no file name");
    const std::string json_path =
        (std::filesystem::path(options_.masks_dir) / (stem + ".json")).string();
    std::vector<robohop::Segment> segments =
        ReadCocoRleMasks(json_path, image_bgr.rows, image_bgr.cols);
    DropSmallSegments(segments, image_bgr.rows, image_bgr.cols, options_.min_area_fraction);
    return segments;
  }

  std::string Name() const override { return "coco-rle"; }

 private:
  SegmenterOptions options_;
};

}  // namespace

std::unique_ptr<Segmenter> MakeCocoRleSegmenter(const SegmenterOptions& options) {
  return std::make_unique<CocoRleSegmenter>(options);
}

}  // namespace internal
}  // namespace robohop
