// SAM automatic mask generation end to end on the stand-in decoder with
// known outputs (tools/export/make_sam_test_models.py documents them), and
// every model-loading error.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/models/sam_segmenter.h"
#include "robohop/models/sam_test_support.h"
#include "robohop/models/segmenters.h"

namespace robohop::models {
namespace {

namespace fs = std::filesystem;

SegmenterOptions SamOpts(const std::string& models, const std::string& name = "sam_tiny") {
  SegmenterOptions o;
  o.method = SegmenterMethod::kSam;
  o.model_dir = models + "/" + name;
  o.sam.points_per_side = 8;
  o.min_area_fraction = 0;
  return o;
}

cv::Mat TestImage(int h, int w) {
  cv::Mat img(h, w, CV_8UC3);
  cv::randu(img, 0, 255);
  return img;
}

struct Expected {
  double px, py;  // prompt point, image frame
  float iou;
  int cx, cy;     // mask centre (image px == low-res px for this image)
};

// The stand-in's mask 0 per grid cell, kept by NMS: the highest predicted
// IoU (largest u mod 64), the first point on ties; sorted as SAM's NMS
// output (descending IoU, stable).
std::vector<Expected> ExpectedMasks(int h, int w, int n) {
  std::vector<Expected> best;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double px = (2.0 * i + 1) / (2.0 * n) * w, py = (2.0 * j + 1) / (2.0 * n) * h;
      const double u = px * 4 * 256 / 1024.0, v = py * 4 * 256 / 1024.0;  // scale 4 here
      const int cx = static_cast<int>(std::floor(u / 64)) * 64 + 32;
      const int cy = static_cast<int>(std::floor(v / 64)) * 64 + 32;
      const float iou = static_cast<float>(0.9 + 0.09 * std::fmod(u, 64.0) / 64.0);
      auto it = std::find_if(best.begin(), best.end(),
                             [&](const Expected& e) { return e.cx == cx && e.cy == cy; });
      if (it == best.end()) best.push_back({px, py, iou, cx, cy});
      else if (iou > it->iou + 1e-6f) *it = {px, py, iou, cx, cy};
    }
  std::stable_sort(best.begin(), best.end(),
                   [](const Expected& a, const Expected& b) { return a.iou > b.iou + 1e-6f; });
  return best;
}

TEST(SamSegmenter, KnownDecoderEndToEnd) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  const int h = 192, w = 256;  // resized 768 x 1024: low-res px = image px
  auto gen = CreateSamGenerator(SamOpts(models));
  const auto records = gen->Generate(TestImage(h, w));
  const std::vector<Expected> expected = ExpectedMasks(h, w, 8);
  ASSERT_EQ(expected.size(), 12u);
  ASSERT_EQ(records.size(), expected.size());
  for (std::size_t k = 0; k < records.size(); ++k) {
    const auto& r = records[k];
    const Expected& e = expected[k];
    SCOPED_TRACE("record " + std::to_string(k));
    EXPECT_NEAR(r.predicted_iou, e.iou, 1e-5);
    EXPECT_NEAR(r.point_coords.x, e.px, 1e-9);
    EXPECT_NEAR(r.point_coords.y, e.py, 1e-9);
    EXPECT_FLOAT_EQ(r.stability_score, 1.f);
    EXPECT_EQ(r.bbox, (std::array<int, 4>{e.cx - 16, e.cy - 16, 31, 31}));
    EXPECT_EQ(r.area, 32 * 32);
    EXPECT_EQ(r.crop_box, (std::array<int, 4>{0, 0, w, h}));
    cv::Mat want(h, w, CV_8U, cv::Scalar(0));
    want(cv::Rect(e.cx - 16, e.cy - 16, 32, 32)).setTo(1);
    EXPECT_EQ(r.segmentation, EncodeMask(want));
  }
  const SamTiming& t = gen->last_timing();
  EXPECT_EQ(t.crops, 1);
  EXPECT_EQ(t.masks_decoded, 64 * 3);
  EXPECT_EQ(t.decoder_calls, 1);  // points_per_batch 64
}

TEST(SamSegmenter, ThresholdsTakeEffect) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  const cv::Mat img = TestImage(192, 256);
  SegmenterOptions o = SamOpts(models);
  o.sam.points_per_batch = 5;  // several batches, a short last one
  o.sam.pred_iou_thresh = 0.4;  // mask 1 (iou 0.5) now passes
  auto a = CreateSamGenerator(o);
  const auto with_m1 = a->Generate(img);
  EXPECT_EQ(with_m1.size(), 24u);
  EXPECT_EQ(a->last_timing().decoder_calls, 13);
  EXPECT_EQ(std::count_if(with_m1.begin(), with_m1.end(),
                          [](const auto& r) { return r.area == 48 * 48; }), 12);
  o = SamOpts(models);
  o.sam.stability_score_thresh = 0;  // soft mask 2 (stability 0) now passes
  const auto with_m2 = CreateSamGenerator(o)->Generate(img);
  ASSERT_EQ(with_m2.size(), 24u);
  EXPECT_NEAR(with_m2[0].predicted_iou, 0.99, 1e-6);
  EXPECT_EQ(with_m2[0].stability_score, 0.f);
  o.sam.stability_score_thresh = 0.95;
  o.sam.box_nms_thresh = 1.0;  // nothing suppressed: 4 points per cell
  EXPECT_EQ(CreateSamGenerator(o)->Generate(img).size(), 64u);
}

TEST(SamSegmenter, SegmentsAndAreaFilter) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  const cv::Mat img = TestImage(192, 256);
  SegmenterOptions o = SamOpts(models);
  auto seg = CreateSamSegmenter(o);
  const auto segments = seg->Segment(img, "frame.png");
  ASSERT_EQ(segments.size(), 12u);
  EXPECT_EQ(segments[0].area, 1024);
  EXPECT_GT(segments[0].predicted_iou, 0.88f);
  EXPECT_EQ(seg->Name(), "sam");
  o.min_area_fraction = 0.03;  // 1474 px > 1024
  EXPECT_TRUE(CreateSamSegmenter(o)->Segment(img, "frame.png").empty());
}

TEST(SamSegmenter, CropLayersRun) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  SegmenterOptions o = SamOpts(models);
  o.sam.points_per_side = 4;
  o.sam.crop_n_layers = 1;
  o.sam.min_mask_region_area = 50;
  auto gen = CreateSamGenerator(o);
  const auto records = gen->Generate(TestImage(192, 256));
  EXPECT_EQ(gen->last_timing().crops, 5);
  ASSERT_FALSE(records.empty());
  for (const auto& r : records) {
    EXPECT_GT(r.area, 0);
    EXPECT_EQ(r.segmentation.height, 192);
    EXPECT_LE(r.bbox[0] + r.bbox[2], 256);
    EXPECT_LE(r.crop_box[2] * r.crop_box[3], 256 * 192);
  }
}

// Issue 31: given the frame as it came (3x the size), SAM cuts its crops
// from it and still returns masks at the processing size; the stand-in's
// masks do not depend on the pixels, so they are Segment's own. A source
// that is no BGR image is refused naming the image.
TEST(SamSegmenter, FrameAsItCameGivesMasksAtTheProcessingSize) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  SegmenterOptions o = SamOpts(models);
  o.sam.points_per_side = 4;
  for (const int layers : {0, 1}) {
    o.sam.crop_n_layers = layers;
    auto seg = CreateSamSegmenter(o);
    const cv::Mat image = TestImage(64, 96);
    cv::Mat source;
    cv::resize(image, source, {288, 192}, 0, 0, cv::INTER_LINEAR);
    const auto a = seg->SegmentFrame(image, source, "f.png");
    const auto b = seg->Segment(image, "f.png");
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a.size(), b.size()) << "crop layers " << layers;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].mask.height, 64);
      EXPECT_EQ(a[i].mask.width, 96);
      EXPECT_EQ(a[i].mask, b[i].mask);
    }
    EXPECT_THROW(seg->SegmentFrame(image, cv::Mat(192, 288, CV_8UC1), "f.png"), Error);
  }
}

std::string ErrorOf(const SegmenterOptions& o, bool generate = false) {
  try {
    auto gen = CreateSamGenerator(o);
    if (generate) gen->Generate(TestImage(64, 64));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

fs::path CopyFolder(const std::string& from, const std::string& name) {
  const fs::path to = fs::temp_directory_path() / (name + std::to_string(::getpid()));
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
  return to;
}

TEST(SamSegmenter, LoadingErrors) {
  ROBOHOP_REQUIRE_SAM_MODELS(models);
  EXPECT_NE(ErrorOf(SamOpts(models, "fastsam_tiny")).find("is a fastsam model, expected sam"),
            std::string::npos);
  EXPECT_NE(ErrorOf(SamOpts(models, "no_such_folder")).find("does not exist"), std::string::npos);
  EXPECT_NE(ErrorOf(SamOpts(models, "sam_bad_decoder"))
                .find("prompt_decoder low-res masks (probe) has shape [2, 2, 256, 256]"),
            std::string::npos);
  const std::string enc = ErrorOf(SamOpts(models, "sam_bad_encoder"), true);
  EXPECT_NE(enc.find("image_encoder output has shape [1, 256, 32, 32], expected [1, 256, 64, 64]"),
            std::string::npos) << enc;
  const fs::path missing = CopyFolder(models + "/sam_tiny", "robohop_sam_missing");
  fs::remove(missing / "prompt_decoder.pt");
  SegmenterOptions o = SamOpts(models);
  o.model_dir = missing.string();
  EXPECT_NE(ErrorOf(o).find("prompt_decoder"), std::string::npos) << ErrorOf(o);
  std::ofstream(missing / "prompt_decoder.pt") << "not torchscript";
  EXPECT_NE(ErrorOf(o).find("not a loadable TorchScript"), std::string::npos) << ErrorOf(o);
  fs::remove_all(missing);
  o = SamOpts(models);
  o.sam.points_per_side = 0;
  EXPECT_NE(ErrorOf(o).find("points_per_side"), std::string::npos);
}

}  // namespace
}  // namespace robohop::models
