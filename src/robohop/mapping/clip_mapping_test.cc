// Mapping with neural models: options JSON round trip, CLIP vectors in the
// map, stuff removal before edges, append checks (tiny test models).
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/models/segment_inputs.h"
#include "robohop/models/runtime.h"
#include "robohop/models/test_models.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

cv::Mat Scene() {
  cv::Mat image(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));  // white wall
  cv::rectangle(image, cv::Rect(20, 30, 40, 40), cv::Scalar(0, 0, 255), cv::FILLED);   // red
  cv::rectangle(image, cv::Rect(100, 30, 40, 40), cv::Scalar(0, 255, 0), cv::FILLED);  // green
  return image;
}

MapBuildOptions ModelOptions(const std::string& dir) {
  MapBuildOptions o;
  o.processing_width = 160;
  o.describer.method = DescriberMethod::kDinov2;
  o.describer.model_dir = dir + "/dinov2_tiny";
  o.clip.model_dir = dir + "/clip_tiny";
  return o;
}

TEST(MapBuildOptionsJson, RoundTripsModelAndClipFields) {
  MapBuildOptions o;
  o.segmenter.method = SegmenterMethod::kSam;
  o.segmenter.model_dir = "/m/sam";
  o.segmenter.device = Device::kCuda;
  o.segmenter.sam.points_per_side = 16;
  o.segmenter.sam.pred_iou_thresh = 0.8;
  o.segmenter.sam.crop_n_layers = 1;
  o.segmenter.fastsam.confidence = 0.3;
  o.describer.method = DescriberMethod::kClip;
  o.describer.model_dir = "/m/clip";
  o.clip.model_dir = "/m/clip";
  o.clip.stuff = "flag";
  o.clip.stuff_labels = {"grass", "sky"};
  o.clip.thing_labels = {"thing", "object"};
  o.graph.inter_threshold = 0.5f;
  const MapBuildOptions r = MapBuildOptions::FromJson(o.ToJson());
  EXPECT_EQ(r.ToJson(), o.ToJson());
  EXPECT_EQ(r.segmenter.model_dir, "/m/sam");
  EXPECT_EQ(r.segmenter.device, Device::kCuda);
  EXPECT_EQ(r.segmenter.sam.points_per_side, 16);
  EXPECT_EQ(r.segmenter.sam.crop_n_layers, 1);
  EXPECT_DOUBLE_EQ(r.segmenter.fastsam.confidence, 0.3);
  EXPECT_EQ(r.describer.model_dir, "/m/clip");
  EXPECT_EQ(r.clip.stuff, "flag");
  EXPECT_EQ(r.clip.stuff_labels, (std::vector<std::string>{"grass", "sky"}));
  EXPECT_EQ(r.clip.thing_labels, (std::vector<std::string>{"thing", "object"}));
  // Old maps (no clip block) read with the defaults.
  const MapBuildOptions old = MapBuildOptions::FromJson("{\"describer\": {\"method\": \"classical\"}}");
  EXPECT_TRUE(old.clip.model_dir.empty());
  EXPECT_EQ(old.clip.stuff, "off");
}

TEST(MapBuildOptionsJson, ValidatesClipAndModelFields) {
  MapBuildOptions o;
  std::string error;
  o.clip.stuff = "remove";
  EXPECT_FALSE(o.IsValid(&error));
  // The field by its declared name (the CLI's flag derives from it).
  EXPECT_EQ(error, "clip.model_dir must be set for stuff \"remove\"");
  o.clip.model_dir = "/x";
  o.clip.stuff = "maybe";
  EXPECT_FALSE(o.IsValid(&error));
  o.clip.stuff = "remove";
  o.clip.stuff_labels = {};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("labels"), std::string::npos) << error;
  MapBuildOptions m;
  m.describer.method = DescriberMethod::kDinov2;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "describer.model_dir must be set for method \"dinov2\" (a model folder written by tools/export/)");
  m.describer.method = DescriberMethod::kClassical;
  m.segmenter.method = SegmenterMethod::kSam;
  m.segmenter.model_dir = "/s";
  m.segmenter.sam.points_per_side = 0;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "segmenter.sam.points_per_side must be in [1, 256], got 0");
  m.segmenter.sam.points_per_side = 32;
  m.segmenter.sam.box_nms_thresh = 0;
  EXPECT_FALSE(m.IsValid(&error));
  m.segmenter.sam.box_nms_thresh = 0.7;
  EXPECT_TRUE(m.IsValid(&error)) << error;
  m.segmenter.method = SegmenterMethod::kFastSam;
  m.segmenter.fastsam.image_size = 100;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "segmenter.fastsam.image_size must be a multiple of 32, got 100");
}

TEST(DefaultThresholds, PerDescriber) {
  EXPECT_FLOAT_EQ(DefaultInterThreshold(DescriberMethod::kClassical), GraphOptions{}.inter_threshold);
  EXPECT_LT(DefaultInterThreshold(DescriberMethod::kDinov2), DefaultInterThreshold(DescriberMethod::kClassical));
  EXPECT_LT(DefaultMatchThreshold(DescriberMethod::kClip), DefaultMatchThreshold(DescriberMethod::kClassical));
}

TEST(ClipMapping, FillsClipVectorsAndDinoDescriptors) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const TopologicalMap map = BuildMapFromImages({Scene(), Scene()}, ModelOptions(dir));
  EXPECT_EQ(map.descriptor_name, "dinov2:tiny_dinov2:1");
  ASSERT_TRUE(map.clip.has_value());
  EXPECT_EQ(map.clip->rows(), static_cast<Eigen::Index>(map.NumNodes()));
  EXPECT_EQ(map.clip->cols(), 3);
  EXPECT_EQ(map.descriptors.cols(), 5);
  // One node is the red block: its CLIP vector points along (1, -1, -1).
  const Eigen::Vector3f red = Eigen::Vector3f(1, -1, -1).normalized();
  float best = -1;
  for (Eigen::Index i = 0; i < map.clip->rows(); ++i) best = std::max(best, map.clip->row(i).dot(red.transpose()));
  EXPECT_GT(best, 0.99f);
  const MapBuildOptions stored = MapBuildOptions::FromJson(map.build_options_json);
  EXPECT_EQ(stored.clip.model_dir, dir + "/clip_tiny");
}

TEST(ClipMapping, RemovesStuffBeforeEdges) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  MapBuildOptions keep = ModelOptions(dir);
  MapBuildOptions remove = keep;
  remove.clip.stuff = "remove";
  const TopologicalMap all = BuildMapFromImages({Scene(), Scene()}, keep);
  const TopologicalMap things = BuildMapFromImages({Scene(), Scene()}, remove);
  ASSERT_TRUE(things.clip.has_value());
  EXPECT_LT(things.NumNodes(), all.NumNodes());
  EXPECT_EQ(things.NumFrames(), 2u);
  // No white (wall) node survives; the red and green blocks do.
  const Eigen::Vector3f white = Eigen::Vector3f(1, 1, 1).normalized();
  for (Eigen::Index i = 0; i < things.clip->rows(); ++i)
    EXPECT_LT(things.clip->row(i).dot(white.transpose()), 0.9f) << i;
  for (const Edge& e : things.edges) {
    EXPECT_LT(e.source.value, things.NumNodes());
    EXPECT_LT(e.target.value, things.NumNodes());
  }
  EXPECT_GE(things.NumNodes(), 4u);
}

}  // namespace
}  // namespace robohop

namespace robohop {
namespace {

TEST(ClipMapping, AppendChecksDescriptorNameAndClipVectors) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  testing::TempDir tmp;
  const std::string image = tmp.File("a.png");
  cv::imwrite(image, Scene());
  const MapBuildOptions models = ModelOptions(dir);
  const TopologicalMap map = BuildMap({image}, models);
  MapBuildOptions classical;
  classical.processing_width = 160;
  try {
    BuildMap({image}, classical, {}, &map);
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("built with descriptor 'dinov2:tiny_dinov2:1'"), std::string::npos)
        << e.what();
  }
  MapBuildOptions no_clip = models;
  no_clip.clip.model_dir.clear();
  try {
    BuildMap({image}, no_clip, {}, &map);
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CLIP vectors"), std::string::npos) << e.what();
  }
  const TopologicalMap longer = BuildMap({image}, models, {}, &map);
  EXPECT_EQ(longer.NumFrames(), 2u);
  ASSERT_TRUE(longer.clip.has_value());
  EXPECT_EQ(longer.clip->rows(), static_cast<Eigen::Index>(longer.NumNodes()));
}

// Issue 31. The tiny DINOv2 (input 70x56, 5x4 patches of 14 px) gives each
// patch its mean RGB / 255 and its grid position (make_test_models.py): its
// patch features of `input`, resized to the model input as the describer
// resizes (area when shrinking, else linear).
Matrix TinyDinoFeatures(const cv::Mat& input_any_size) {
  cv::Mat input;
  const bool shrink = input_any_size.cols > 70 && input_any_size.rows > 56;
  cv::resize(input_any_size, input, {70, 56}, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  Matrix f = Matrix::Zero(20, 5);
  for (int y = 0; y < 56; ++y)
    for (int x = 0; x < 70; ++x) {
      const cv::Vec3b p = input.at<cv::Vec3b>(y, x);
      const int cell = (y / 14) * 5 + x / 14;
      for (int c = 0; c < 3; ++c) f(cell, c) += p[2 - c] / (255.0f * 14 * 14);
      f(cell, 3) = static_cast<float>(y / 14);
      f(cell, 4) = static_cast<float>(x / 14);
    }
  return f;
}

float MinRowCosine(const Matrix& a, const Matrix& b) {
  float m = 1;
  for (Eigen::Index r = 0; r < a.rows(); ++r) m = std::min(m, a.row(r).normalized().dot(b.row(r).normalized()));
  return m;
}

// A 960x540 frame mapped at processing width 48 (48x27): the model sees the
// frame resized once, straight to its 70x56 input, not the 48x27 image
// stretched back up; the masks stay at 48x27. Under model_input "processed"
// (a map built before) it sees the old input.
TEST(ModelInput, DinoSeesTheFrameResizedOnceToItsInput) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  // Red and blue cells on the patch grid (192 x 135 px each): a patch of the
  // frame is one colour; the 48x27 image blurs them at every cell border.
  cv::Mat frame(540, 960, CV_8UC3);
  for (int gy = 0; gy < 4; ++gy)
    for (int gx = 0; gx < 5; ++gx)
      frame(cv::Rect(gx * 192, gy * 135, 192, 135))
          .setTo((gx + gy) % 2 ? cv::Scalar(255, 40, 0) : cv::Scalar(0, 40, 255));
  const cv::Size processed(48, 27);
  auto rect = [&](cv::Rect r) {
    cv::Mat m = cv::Mat::zeros(processed, CV_8U);
    m(r).setTo(255);
    return MakeSegment(EncodeMask(m));
  };
  const std::vector<Segment> segments = {rect({0, 0, 9, 6}), rect({10, 7, 9, 6}), rect({38, 20, 10, 7}),
                                         rect({5, 3, 30, 15}), rect({0, 0, 48, 27})};
  MapBuildOptions o;
  o.processing_width = 48;
  o.describer.method = DescriberMethod::kDinov2;
  o.describer.model_dir = dir + "/dinov2_tiny";
  ASSERT_EQ(o.model_input, "original");
  FrameProcessor processor(o);
  const PreparedImage prepared = processor.PrepareImage(frame, "frame.png");
  ASSERT_EQ(prepared.image.size(), processed);
  ASSERT_EQ(prepared.source.size(), frame.size());
  const Matrix got = processor.Complete(prepared, segments, std::nullopt, "frame.png").descriptors;

  const Matrix weights = models::PatchWeights(segments, processed, 4, 5);
  const Matrix direct = models::PoolPatchFeatures(weights, TinyDinoFeatures(frame));
  cv::Mat small;
  cv::resize(frame, small, processed, 0, 0, cv::INTER_AREA);
  const Matrix old = models::PoolPatchFeatures(weights, TinyDinoFeatures(small));
  ASSERT_EQ(got.rows(), direct.rows());
  EXPECT_GE(MinRowCosine(got, direct), 0.99999f);
  EXPECT_LT(MinRowCosine(got, old), 0.999f);  // the old path is measurably another input
  EXPECT_LT(MinRowCosine(direct, old), 0.999f);

  o.model_input = "processed";
  FrameProcessor before(o);
  const PreparedImage p2 = before.PrepareImage(frame, "frame.png");
  EXPECT_TRUE(p2.source.empty());
  EXPECT_GE(MinRowCosine(before.Complete(p2, segments, std::nullopt, "frame.png").descriptors, old), 0.99999f);
}

// The frame kept for the models gets the processed image's exposure and
// photometric normalization (the same gain and lookup table): shrunk to the
// processing size it is the processed image, within rounding (a smooth
// frame: the lookup table then commutes with the averaging).
TEST(ModelInput, TheFrameAsItCameIsNormalizedAsTheProcessedImage) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  cv::Mat frame(540, 960, CV_8UC3);  // dark gradients: automatic exposure brightens them
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x)
      frame.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(10 + x / 12), static_cast<uchar>(20 + y / 6),
                                            static_cast<uchar>(40 + (x + y) / 30));
  MapBuildOptions o;
  o.processing_width = 320;
  o.describer.method = DescriberMethod::kDinov2;
  o.describer.model_dir = dir + "/dinov2_tiny";
  for (const bool photometry : {false, true}) {
    o.exposure_percentile = 90;
    o.normalize_photometry = photometry;
    const PreparedImage p = FrameProcessor(o).PrepareImage(frame, "frame.png");
    ASSERT_EQ(p.source.size(), frame.size());
    cv::Mat shrunk;
    cv::resize(p.source, shrunk, p.image.size(), 0, 0, cv::INTER_AREA);
    EXPECT_LE(cv::norm(shrunk, p.image, cv::NORM_INF), 2) << "photometry " << photometry;
    EXPECT_GT(cv::norm(p.source, frame, cv::NORM_INF), 20) << "photometry " << photometry;
  }
}

// The option is recorded with the map; a record without it (a map built
// before) reads as "processed"; anything else is refused by name.
TEST(ModelInput, RecordedInTheBuildOptionsAndOldMapsReadAsProcessed) {
  MapBuildOptions o;
  EXPECT_NE(o.ToJson().find("\"model_input\":\"original\""), std::string::npos) << o.ToJson();
  EXPECT_EQ(MapBuildOptions::FromJson(o.ToJson()).model_input, "original");
  o.model_input = "processed";
  EXPECT_EQ(MapBuildOptions::FromJson(o.ToJson()).model_input, "processed");
  EXPECT_EQ(MapBuildOptions::FromJson("{\"describer\": {\"method\": \"dinov2\"}}").model_input, "processed");
  o.model_input = "native";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "model_input must be original or processed, got 'native'");
}

// The CLIP vectors and the classical describer: CLIP crops come from the
// frame as it came (they differ from the processed image's), while the
// classical descriptors are those of the processed image exactly.
TEST(ModelInput, ClipCropsFromTheFrameClassicalFromTheProcessedImage) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  cv::Mat frame(540, 960, CV_8UC3);
  cv::randu(frame, 0, 255);
  cv::GaussianBlur(frame, frame, {0, 0}, 2);
  MapBuildOptions o;
  o.processing_width = 96;
  o.clip.model_dir = dir + "/clip_tiny";
  MapBuildOptions old = o;
  old.model_input = "processed";
  const FrameObservation a = FrameProcessor(o).ProcessImage(frame, "frame.png");
  const FrameObservation b = FrameProcessor(old).ProcessImage(frame, "frame.png");
  ASSERT_EQ(a.segments.size(), b.segments.size());
  ASSERT_TRUE(a.clip && b.clip);
  EXPECT_EQ((a.descriptors - b.descriptors).cwiseAbs().maxCoeff(), 0.0f);  // classical: unchanged
  EXPECT_GT((*a.clip - *b.clip).cwiseAbs().maxCoeff(), 1e-3f);
  MapBuildOptions plain;  // no model at all: nothing of the frame is kept
  plain.processing_width = 96;
  EXPECT_TRUE(FrameProcessor(plain).PrepareImage(frame, "frame.png").source.empty());
}

}  // namespace
}  // namespace robohop
