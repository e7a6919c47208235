// FastSAM decoding on the stand-in YOLOv8-seg model with known boxes,
// coefficients and prototypes (tools/export/make_sam_test_models.py), and
// the model-loading errors.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/models/fastsam_decode.h"
#include "robohop/models/naive_bilinear_test_util.h"
#include "robohop/models/sam_test_support.h"
#include "robohop/models/segmenters.h"

namespace robohop::models {
namespace {

SegmenterOptions FastOpts(const std::string& models, const std::string& name = "fastsam_tiny") {
  SegmenterOptions o;
  o.method = SegmenterMethod::kFastSam;
  o.model_dir = models + "/" + name;
  o.fastsam.image_size = 64;
  o.min_area_fraction = 0;
  return o;
}

using test_util::NaiveBilinear;

// Expected image mask of a stand-in anchor (cx, cy, w, h) for a 64 x 128
// (h x w) image (letterbox gain 0.5, top pad 16), computed the way
// ultralytics' process_mask + scale_image define it: sigmoid(10) on the
// proto cells r with x1/4 <= r < x2/4 (16 x 16 grid), 0 elsewhere; x4
// bilinear to 64 x 64, > 0.5; rows 16..47; x2 bilinear to 64 x 128, > 0.5.
cv::Mat ExpectedMask(double cx, double cy, double bw, double bh) {
  const double x1 = (cx - bw / 2) / 4, x2 = (cx + bw / 2) / 4;
  const double y1 = (cy - bh / 2) / 4, y2 = (cy + bh / 2) / 4;
  std::vector<double> proto(16 * 16, 0.0);
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < 16; ++c)
      if (c >= x1 && c < x2 && r >= y1 && r < y2) proto[r * 16 + c] = 1 / (1 + std::exp(-10.0));
  const std::vector<double> up = NaiveBilinear(proto, 16, 16, 64, 64);
  std::vector<double> inner(32 * 64);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) inner[y * 64 + x] = up[(y + 16) * 64 + x] > 0.5 ? 1 : 0;
  const std::vector<double> image = NaiveBilinear(inner, 32, 64, 64, 128);
  cv::Mat m(64, 128, CV_8U);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 128; ++x) m.at<std::uint8_t>(y, x) = image[y * 128 + x] > 0.5;
  return m;
}

cv::Mat Image() {
  cv::Mat img(64, 128, CV_8UC3);
  cv::randu(img, 0, 255);
  return img;
}

TEST(FastSam, DecodesKnownOutputs) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  auto seg = CreateFastSamSegmenter(FastOpts(models));
  const auto s = seg->Segment(Image(), "f.png");
  ASSERT_EQ(s.size(), 3u);  // D (0.3) under confidence 0.5; B kept at IoU 0.9
  EXPECT_FLOAT_EQ(s[0].predicted_iou, 0.9f);
  EXPECT_FLOAT_EQ(s[1].predicted_iou, 0.8f);
  EXPECT_FLOAT_EQ(s[2].predicted_iou, 0.6f);
  // Proto 0 is +10 everywhere: the masks are the box crops, not the image.
  EXPECT_EQ(s[0].mask, EncodeMask(ExpectedMask(20, 30, 16, 16)));
  EXPECT_EQ(s[1].mask, EncodeMask(ExpectedMask(21, 31, 16, 16)));
  EXPECT_EQ(s[2].mask, EncodeMask(ExpectedMask(44, 40, 12, 20)));
  // Box (12, 22)-(28, 38) -> proto cells 3..6 x 6..9 -> letterbox 12..27 x
  // 24..39 -> image 24..55 x 16..47.
  EXPECT_EQ(s[0].bbox, (BoundingBox{24, 16, 32, 32}));
  EXPECT_LT(s[0].area, 32 * 32);  // bilinear rounds the corners
  EXPECT_GT(s[0].area, 32 * 32 - 40);
  EXPECT_EQ(seg->Name(), "fastsam");
}

TEST(FastSam, ConfidenceAndIouOptions) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  SegmenterOptions o = FastOpts(models);
  o.fastsam.iou = 0.7;  // IoU(A, B) = 225 / 287 = 0.78
  auto a = CreateFastSamSegmenter(o)->Segment(Image(), "f.png");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_FLOAT_EQ(a[1].predicted_iou, 0.6f);
  o = FastOpts(models);
  o.fastsam.confidence = 0.65;
  EXPECT_EQ(CreateFastSamSegmenter(o)->Segment(Image(), "f.png").size(), 2u);
  o.fastsam.confidence = 0.2;
  EXPECT_EQ(CreateFastSamSegmenter(o)->Segment(Image(), "f.png").size(), 4u);
  o.fastsam.max_detections = 1;
  EXPECT_EQ(CreateFastSamSegmenter(o)->Segment(Image(), "f.png").size(), 1u);
}

// Issue 31: given the frame as it came (4x the size), FastSAM letterboxes
// it and still returns masks at the processing size (the stand-in's masks
// do not depend on the pixels: those of Segment).
TEST(FastSam, FrameAsItCameGivesMasksAtTheProcessingSize) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  auto seg = CreateFastSamSegmenter(FastOpts(models));
  const cv::Mat image = Image();
  cv::Mat source;
  cv::resize(image, source, {512, 256}, 0, 0, cv::INTER_LINEAR);
  const auto a = seg->SegmentFrame(image, source, "f.png");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].mask, EncodeMask(ExpectedMask(20, 30, 16, 16)));
  EXPECT_EQ(a[2].mask, EncodeMask(ExpectedMask(44, 40, 12, 20)));
  EXPECT_THROW(seg->SegmentFrame(image, cv::Mat(256, 512, CV_8UC1), "f.png"), Error);
}

std::string ErrorOf(const SegmenterOptions& o) {
  try {
    CreateFastSamSegmenter(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(FastSam, LoadingErrors) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  EXPECT_NE(ErrorOf(FastOpts(models, "sam_tiny")).find("is a sam model, expected fastsam"),
            std::string::npos);
  EXPECT_NE(ErrorOf(FastOpts(models, "fastsam_bad"))
                .find("model protos (probe) has shape [1, 32, 8, 8], expected [1, 32, 16, 16]"),
            std::string::npos) << ErrorOf(FastOpts(models, "fastsam_bad"));
  SegmenterOptions o = FastOpts(models);
  o.fastsam.image_size = 640;
  EXPECT_NE(ErrorOf(o).find("image_size 640 differs"), std::string::npos);
  o = FastOpts(models);
  o.fastsam.iou = 0;
  EXPECT_NE(ErrorOf(o).find("fastsam.iou"), std::string::npos);
}

}  // namespace
}  // namespace robohop::models
