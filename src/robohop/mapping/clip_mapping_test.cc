// Mapping with neural models: options JSON round trip, CLIP vectors in the
// map, stuff removal before edges, append checks (tiny test models).
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/mapping/map_builder.h"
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
  o.describer.method = "dinov2";
  o.describer.model_dir = dir + "/dinov2_tiny";
  o.clip.model_dir = dir + "/clip_tiny";
  return o;
}

TEST(MapBuildOptionsJson, RoundTripsModelAndClipFields) {
  MapBuildOptions o;
  o.segmenter.method = "sam";
  o.segmenter.model_dir = "/m/sam";
  o.segmenter.device = "cuda";
  o.segmenter.sam.points_per_side = 16;
  o.segmenter.sam.pred_iou_thresh = 0.8;
  o.segmenter.sam.crop_n_layers = 1;
  o.segmenter.fastsam.confidence = 0.3;
  o.describer.method = "clip";
  o.describer.model_dir = "/m/clip";
  o.clip.model_dir = "/m/clip";
  o.clip.stuff = "flag";
  o.clip.stuff_labels = {"grass", "sky"};
  o.clip.thing_labels = {"thing", "object"};
  o.graph.inter_threshold = 0.5f;
  const MapBuildOptions r = MapBuildOptions::FromJson(o.ToJson());
  EXPECT_EQ(r.ToJson(), o.ToJson());
  EXPECT_EQ(r.segmenter.model_dir, "/m/sam");
  EXPECT_EQ(r.segmenter.device, "cuda");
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
  // The field, which the CLI turns into its flag (--clip-model).
  EXPECT_NE(error.find("ClipMapOptions.model_dir"), std::string::npos) << error;
  o.clip.model_dir = "/x";
  o.clip.stuff = "maybe";
  EXPECT_FALSE(o.IsValid(&error));
  o.clip.stuff = "remove";
  o.clip.stuff_labels = {};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("labels"), std::string::npos) << error;
  MapBuildOptions m;
  m.describer.method = "dinov2";
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_NE(error.find("DescriberOptions.model_dir"), std::string::npos) << error;
  m.describer.method = "classical";
  m.segmenter.method = "sam";
  m.segmenter.model_dir = "/s";
  m.segmenter.sam.points_per_side = 0;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_NE(error.find("SamOptions.points_per_side"), std::string::npos) << error;
  m.segmenter.sam.points_per_side = 32;
  m.segmenter.sam.box_nms_thresh = 0;
  EXPECT_FALSE(m.IsValid(&error));
  m.segmenter.sam.box_nms_thresh = 0.7;
  EXPECT_TRUE(m.IsValid(&error)) << error;
  m.segmenter.method = "fastsam";
  m.segmenter.fastsam.image_size = 100;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_NE(error.find("FastSamOptions.image_size"), std::string::npos) << error;
}

TEST(DefaultThresholds, PerDescriber) {
  EXPECT_FLOAT_EQ(DefaultInterThreshold("classical"), GraphOptions{}.inter_threshold);
  EXPECT_LT(DefaultInterThreshold("dinov2"), DefaultInterThreshold("classical"));
  EXPECT_LT(DefaultMatchThreshold("clip"), DefaultMatchThreshold("classical"));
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

}  // namespace
}  // namespace robohop
