// Torch-free tests of SAM's automatic mask generation core against SAM's
// formulas (segment_anything/utils/amg.py), computed independently here.
#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/models/naive_bilinear_test_util.h"
#include "robohop/models/sam_amg.h"
#include "robohop/models/sam_amg_pipeline.h"
#include "robohop/models/sam_resize.h"

namespace robohop::models::sam {
namespace {

TEST(SamPointGrid, MatchesBuildPointGridFormula) {
  const int n = 5;
  const std::vector<Point2> grid = BuildPointGrid(n);
  ASSERT_EQ(grid.size(), 25u);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      EXPECT_NEAR(grid[y * n + x].x, (2.0 * x + 1) / (2.0 * n), 1e-12);
      EXPECT_NEAR(grid[y * n + x].y, (2.0 * y + 1) / (2.0 * n), 1e-12);
    }
  EXPECT_EQ(BuildPointGrid(1)[0].x, 0.5);
}

TEST(SamPointGrid, LayersDownscale) {
  const auto grids = BuildAllLayerPointGrids(32, 2, 2);
  ASSERT_EQ(grids.size(), 3u);
  EXPECT_EQ(grids[0].size(), 32u * 32u);
  EXPECT_EQ(grids[1].size(), 16u * 16u);
  EXPECT_EQ(grids[2].size(), 8u * 8u);
  EXPECT_EQ(BuildAllLayerPointGrids(10, 1, 3)[1].size(), 9u);  // int(10/3) = 3
}

TEST(SamCropBoxes, OneLayerAsGenerateCropBoxes) {
  // short side 480, overlap int(512/1500*480) = 163, crop 402 x 322.
  const CropBoxes c = GenerateCropBoxes(480, 640, 1, 512.0 / 1500.0);
  const std::vector<BoxXyxy> expected = {{0, 0, 640, 480},     {0, 0, 402, 322},
                                         {0, 159, 402, 480},   {239, 0, 640, 322},
                                         {239, 159, 640, 480}};
  EXPECT_EQ(c.boxes, expected);
  EXPECT_EQ(c.layers, (std::vector<int>{0, 1, 1, 1, 1}));
  EXPECT_EQ(GenerateCropBoxes(480, 640, 2, 0.3).boxes.size(), 1u + 4u + 16u);
}

TEST(SamTransform, ResizeLongestSide) {
  EXPECT_EQ(PreprocessShape(480, 640, 1024), (std::array<int, 2>{768, 1024}));
  EXPECT_EQ(PreprocessShape(100, 300, 1024), (std::array<int, 2>{341, 1024}));
  const Point2 p = ApplyCoords({300, 50}, 100, 300, 1024);
  EXPECT_NEAR(p.x, 1024.0, 1e-9);
  EXPECT_NEAR(p.y, 50 * 3.41, 1e-9);
}

TEST(SamStability, IntersectionOverUnionOfOffsetThresholds) {
  const float logits[] = {-3.f, -0.5f, 0.5f, 1.5f, 2.f, 0.9f, -1.5f, 3.f};
  // > 1: {1.5, 2, 3} = 3; > -1: {-0.5, 0.5, 1.5, 2, 0.9, 3} = 6.
  EXPECT_FLOAT_EQ(StabilityScore(logits, 8, 0.f, 1.f), 0.5f);
  EXPECT_FLOAT_EQ(StabilityScore(logits, 8, 1.f, 0.f), 1.f);
  const float none[] = {-5.f, -5.f};
  EXPECT_EQ(StabilityScore(none, 2, 0.f, 1.f), 0.f);
}

TEST(SamMaskBox, InclusiveMaxAndEmpty) {
  cv::Mat m(10, 12, CV_8U, cv::Scalar(0));
  m(cv::Rect(3, 2, 4, 5)).setTo(1);
  EXPECT_EQ(MaskBox(m), (BoxXyxy{3, 2, 6, 6}));
  EXPECT_EQ(MaskBox(cv::Mat(4, 4, CV_8U, cv::Scalar(0))), (BoxXyxy{0, 0, 0, 0}));
}

TEST(SamNms, KeepsHigherScoreAboveThresholdOnly) {
  const std::vector<BoxXyxy> boxes = {{0, 0, 10, 10}, {1, 1, 11, 11}, {50, 50, 60, 60}};
  const std::vector<float> scores = {0.9f, 0.95f, 0.5f};
  // IoU(0, 1) = 81 / 119 = 0.68.
  EXPECT_EQ(Nms(boxes, scores, 0.7), (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(Nms(boxes, scores, 0.6), (std::vector<int>{1, 2}));
  // Equal scores: stable order (first wins).
  EXPECT_EQ(Nms(boxes, {0.5f, 0.5f, 0.5f}, 0.6), (std::vector<int>{0, 2}));
}

TEST(SamCropEdge, NearCropButNotImageEdge) {
  const BoxXyxy crop{0, 0, 402, 322}, image{0, 0, 640, 480};
  EXPECT_TRUE(IsBoxNearCropEdge({100, 100, 390, 200}, crop, image));   // right crop edge
  EXPECT_FALSE(IsBoxNearCropEdge({5, 5, 200, 200}, crop, image));      // image corner
  EXPECT_FALSE(IsBoxNearCropEdge({100, 100, 200, 200}, crop, image));
  const BoxXyxy crop2{239, 159, 640, 480};
  EXPECT_TRUE(IsBoxNearCropEdge({10, 100, 100, 200}, crop2, image));  // x0 = 249 near 239
  EXPECT_FALSE(IsBoxNearCropEdge({100, 100, 395, 315}, crop2, image)); // 635, 474: image edge
}

TEST(SamSmallRegions, FillsHolesAndRemovesIslands) {
  cv::Mat m(40, 40, CV_8U, cv::Scalar(0));
  m(cv::Rect(5, 5, 20, 20)).setTo(1);
  m(cv::Rect(10, 10, 2, 2)).setTo(0);   // hole of 4 px
  m(cv::Rect(32, 32, 1, 3)).setTo(1);   // island of 3 px
  cv::Mat holes = m.clone();
  EXPECT_TRUE(RemoveSmallRegions(holes, 10, RegionMode::kHoles));
  EXPECT_EQ(holes.at<std::uint8_t>(10, 10), 1);
  EXPECT_EQ(holes.at<std::uint8_t>(33, 32), 1);  // islands untouched in hole mode
  cv::Mat islands = holes.clone();
  EXPECT_TRUE(RemoveSmallRegions(islands, 10, RegionMode::kIslands));
  EXPECT_EQ(islands.at<std::uint8_t>(33, 32), 0);
  EXPECT_EQ(cv::countNonZero(islands), 400);
  cv::Mat same = islands.clone();
  EXPECT_FALSE(RemoveSmallRegions(same, 10, RegionMode::kIslands));
  // Every island small: the largest stays.
  cv::Mat two(20, 20, CV_8U, cv::Scalar(0));
  two(cv::Rect(1, 1, 2, 2)).setTo(1);
  two(cv::Rect(10, 10, 3, 2)).setTo(1);
  EXPECT_TRUE(RemoveSmallRegions(two, 100, RegionMode::kIslands));
  EXPECT_EQ(cv::countNonZero(two), 6);
  EXPECT_EQ(two.at<std::uint8_t>(10, 10), 1);
}

TEST(SamRle, EncodeRegionEqualsFullMask) {
  cv::Mat region(3, 4, CV_8U, cv::Scalar(0));
  region.at<std::uint8_t>(0, 0) = 1;
  region.at<std::uint8_t>(2, 3) = 1;
  region.at<std::uint8_t>(1, 1) = 1;
  cv::Mat full(9, 7, CV_8U, cv::Scalar(0));
  region.copyTo(full(cv::Rect(2, 5, 4, 3)));
  EXPECT_EQ(EncodeRegion(region, 2, 5, 9, 7), EncodeMask(full));
  EXPECT_EQ(EncodeRegion(region, 0, 0, 3, 4), EncodeMask(region));
  // Runs that continue across columns (region touching the top and bottom).
  cv::Mat ones(3, 2, CV_8U, cv::Scalar(1)), big(3, 5, CV_8U, cv::Scalar(0));
  ones.copyTo(big(cv::Rect(1, 0, 2, 3)));
  EXPECT_EQ(EncodeRegion(ones, 1, 0, 3, 5), EncodeMask(big));
  cv::Mat tall(5, 4, CV_8U, cv::Scalar(0));
  ones.copyTo(tall(cv::Rect(2, 0, 2, 3)));
  EXPECT_EQ(EncodeRegion(ones, 2, 0, 5, 4), EncodeMask(tall));
  cv::Mat low(5, 4, CV_8U, cv::Scalar(0));
  ones.copyTo(low(cv::Rect(0, 2, 2, 3)));
  EXPECT_EQ(EncodeRegion(ones, 0, 2, 5, 4), EncodeMask(low));
}

using test_util::NaiveBilinear;

TEST(SamResize, ComposedTablesEqualTwoInterpolations) {
  // 16 -> 64 (x4), keep 48 x 64 (the resized input), -> 30 x 40.
  const int lr = 16, enc = 64, rh = 48, rw = 64, oh = 30, ow = 40;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::vector<float> map(lr * lr);
  std::vector<double> mapd(lr * lr);
  for (int i = 0; i < lr * lr; ++i) mapd[i] = map[i] = static_cast<float>(noise(rng));
  const std::vector<double> up = NaiveBilinear(mapd, lr, lr, enc, enc);
  std::vector<double> cropped(rh * rw);
  for (int y = 0; y < rh; ++y)
    for (int x = 0; x < rw; ++x) cropped[y * rw + x] = up[y * enc + x];
  const std::vector<double> ref = NaiveBilinear(cropped, rh, rw, oh, ow);
  const auto upt = LinearTable(lr, enc);
  const auto ty = Compose(LinearTable(rh, oh), Truncate(upt, rh));
  const auto tx = Compose(LinearTable(rw, ow), Truncate(upt, rw));
  std::vector<float> scratch;
  const ThresholdedMap r = ResampleThreshold(map.data(), lr, lr, ty, tx, -1.f, 0.f, 1.f, &scratch);
  std::int64_t hi = 0, mid = 0, lo = 0;
  for (double v : ref) {
    hi += v > 1;
    mid += v > 0;
    lo += v > -1;
  }
  EXPECT_NEAR(static_cast<double>(r.count_high), hi, 1);
  EXPECT_NEAR(static_cast<double>(r.count_mid), mid, 1);
  EXPECT_NEAR(static_cast<double>(r.count_low), lo, 1);
  int mismatches = 0;
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      const bool in_region = y >= r.y0 && y < r.y0 + r.region.rows && x >= r.x0 &&
                             x < r.x0 + r.region.cols;
      const bool on = in_region && r.region.at<std::uint8_t>(y - r.y0, x - r.x0);
      if (on != (ref[y * ow + x] > 0) && std::abs(ref[y * ow + x]) > 1e-4) ++mismatches;
    }
  EXPECT_EQ(mismatches, 0);
  // Region shortcut: nothing above `low` -> empty.
  std::vector<float> flat(lr * lr, -5.f);
  EXPECT_TRUE(ResampleThreshold(flat.data(), lr, lr, ty, tx, -1.f, 0.f, 1.f, &scratch)
                  .region.empty());
}

// Low-res logits: +10 inside [x0, x1) x [y0, y1) of the 256 map, -10 outside.
void Square(float* plane, int x0, int y0, int x1, int y1, float inside = 10.f) {
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      plane[y * 256 + x] = (x >= x0 && x < x1 && y >= y0 && y < y1) ? inside : -10.f;
}

TEST(SamPipeline, FiltersNmsAndRecordFields) {
  SamOptions o;
  o.points_per_side = 2;
  const int h = 512, w = 512;  // resized 1024: low-res pixel = 2 image pixels
  const auto plans = PlanCrops(h, w, o);
  ASSERT_EQ(plans.size(), 1u);
  ASSERT_EQ(plans[0].points.size(), 4u);
  EXPECT_EQ(plans[0].points[1].x, 384.0);
  EXPECT_EQ(plans[0].points[1].y, 128.0);
  CropAccumulator acc(o, plans[0], h, w);
  const int masks = 3;
  std::vector<float> logits(4 * masks * 256 * 256);
  std::vector<float> iou(4 * masks);
  auto plane = [&](int b, int m) { return logits.data() + (b * masks + m) * 256 * 256; };
  // Point 0: m0 square 40..80 (kept, iou .95), m1 iou .5 (IoU filter),
  // m2 soft logits 0.5 (stability 0).
  Square(plane(0, 0), 40, 40, 80, 80);  iou[0] = 0.95f;
  Square(plane(0, 1), 40, 40, 120, 120); iou[1] = 0.5f;
  Square(plane(0, 2), 30, 30, 90, 90, 0.5f); iou[2] = 0.99f;
  // Point 1: a near-duplicate of point 0's mask with lower iou (NMS).
  Square(plane(1, 0), 41, 41, 81, 81); iou[3] = 0.9f;
  Square(plane(1, 1), 150, 20, 200, 60); iou[4] = 0.89f;
  Square(plane(1, 2), 0, 0, 0, 0); iou[5] = 0.99f;  // empty
  for (int b = 2; b < 4; ++b)
    for (int m = 0; m < masks; ++m) {
      Square(plane(b, m), 0, 0, 0, 0);
      iou[b * masks + m] = 0.1f;
    }
  acc.AddBatch(logits.data(), iou.data(), 2, masks, plans[0].points.data());
  acc.AddBatch(logits.data() + 2 * masks * 256 * 256, iou.data() + 2 * masks, 2, masks,
               plans[0].points.data() + 2);
  EXPECT_EQ(acc.decoded(), 12);
  const std::vector<SamMaskRecord> rec = MergeCrops(acc.Finish(), 1, o, h, w);
  ASSERT_EQ(rec.size(), 2u);
  // Highest predicted IoU first; square 40..80 low-res = 80..160 image px.
  EXPECT_FLOAT_EQ(rec[0].predicted_iou, 0.95f);
  EXPECT_EQ(rec[0].area, 80 * 80);
  EXPECT_EQ(rec[0].bbox, (std::array<int, 4>{80, 80, 79, 79}));
  EXPECT_FLOAT_EQ(rec[0].stability_score, 1.f);  // sharp +-10 edge
  EXPECT_EQ(rec[0].point_coords.x, 128.0);
  EXPECT_EQ(rec[0].crop_box, (std::array<int, 4>{0, 0, 512, 512}));
  EXPECT_FLOAT_EQ(rec[1].predicted_iou, 0.89f);
  EXPECT_EQ(rec[1].bbox, (std::array<int, 4>{300, 40, 99, 79}));
  EXPECT_EQ(rec[1].point_coords.x, 384.0);
  const std::vector<Segment> segs = RecordsToSegments(rec);
  EXPECT_EQ(segs[0].area, 6400);
  EXPECT_EQ(segs[0].bbox, (BoundingBox{80, 80, 80, 80}));
  // JSON in SAM's coco_rle form, read back by robohop's importer.
  const std::string path =
      (std::filesystem::temp_directory_path() / "robohop_sam_amg_test.json").string();
  WriteRecordsJson(rec, path);
  const std::vector<Segment> back = ReadCocoRleMasks(path, h, w);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].mask, segs[1].mask);
  EXPECT_FLOAT_EQ(back[0].predicted_iou, 0.95f);
  std::filesystem::remove(path);
}

TEST(SamPipeline, SmallRegionsAndCropNms) {
  SamOptions o;
  o.points_per_side = 1;
  o.min_mask_region_area = 100;
  const int h = 512, w = 512;
  const auto plans = PlanCrops(h, w, o);
  CropAccumulator acc(o, plans[0], h, w);
  std::vector<float> logits(3 * 256 * 256);
  Square(logits.data(), 40, 40, 80, 80);
  logits[60 * 256 + 60] = -10.f;  // a 2x2-px hole after upsampling
  logits[200 * 256 + 200] = 10.f; // a 2x2-px island far away
  Square(logits.data() + 256 * 256, 0, 0, 0, 0);
  Square(logits.data() + 2 * 256 * 256, 0, 0, 0, 0);
  const float iou[3] = {0.95f, 0.1f, 0.1f};
  acc.AddBatch(logits.data(), iou, 1, 3, plans[0].points.data());
  const auto rec = MergeCrops(acc.Finish(), 1, o, h, w);
  ASSERT_EQ(rec.size(), 1u);
  EXPECT_EQ(rec[0].area, 80 * 80);  // hole filled, island removed
  EXPECT_EQ(rec[0].bbox, (std::array<int, 4>{80, 80, 79, 79}));
  // Across crops: the same box from a smaller crop wins.
  MaskCandidate big, small;
  big.rle = small.rle = EncodeRegion(cv::Mat(10, 10, CV_8U, cv::Scalar(1)), 100, 100, h, w);
  big.area = small.area = 100;
  big.box = small.box = {100, 100, 109, 109};
  big.crop_box = {0, 0, 512, 512};
  small.crop_box = {0, 0, 300, 300};
  big.predicted_iou = 0.99f;
  small.predicted_iou = 0.9f;
  SamOptions plain;
  const auto merged = MergeCrops({big, small}, 2, plain, h, w);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_FLOAT_EQ(merged[0].predicted_iou, 0.9f);
}

TEST(SamOptionsCheck, NamesTheField) {
  SamOptions o;
  o.points_per_side = 0;
  try {
    CheckSamOptions(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("points_per_side"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop::models::sam
