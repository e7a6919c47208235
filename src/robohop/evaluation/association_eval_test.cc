#include "robohop/evaluation/association_eval.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

namespace fs = std::filesystem;

// --- Hand-built segments and descriptors: the protocol exactly. ---

FrameObservation Frame100(std::vector<cv::Rect> rects) {
  FrameObservation o;
  o.frame.width = o.frame.height = 100;
  for (const cv::Rect& r : rects) {
    cv::Mat m = cv::Mat::zeros(100, 100, CV_8U);
    m(r).setTo(255);
    o.segments.push_back(MakeSegment(EncodeMask(m)));
  }
  return o;
}

Matrix Rows(std::vector<std::vector<float>> rows) {
  Matrix m(static_cast<Eigen::Index>(rows.size()), 4);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < 4; ++c) m(static_cast<Eigen::Index>(r), c) = rows[r][c];
  NormalizeRows(m);
  return m;
}

class HandBuilt : public ::testing::Test {
 protected:
  void SetUp() override {
    // Instances: 1 and 2 are chairs that look the same, 3 a table.
    cv::Mat gt0 = cv::Mat::zeros(100, 100, CV_32S), gt1 = gt0.clone();
    gt0(cv::Rect(0, 0, 20, 20)).setTo(1);
    gt0(cv::Rect(50, 50, 20, 40)).setTo(3);
    gt0(cv::Rect(30, 0, 10, 10)).setTo(2);
    gt1(cv::Rect(10, 10, 20, 20)).setTo(2);
    gt1(cv::Rect(60, 20, 30, 30)).setTo(3);
    gts_ = {gt0, gt1};
    // Image 0: instance 1 exactly; half of instance 3 (IoU 0.5); a big box
    // holding instance 2 (IoU 100 / 1600 < 0.2: unassigned); a 4x4 sliver of
    // instance 1 (16 px < 0.2% of 10000: dropped). Image 1: 2 and 3 exactly.
    obs_ = {Frame100({{0, 0, 20, 20}, {50, 50, 20, 20}, {30, 0, 40, 40}, {0, 0, 4, 4}}),
            Frame100({{10, 10, 20, 20}, {60, 20, 30, 30}})};
    // Chairs share a descriptor; the unassigned box looks exactly like the
    // table of image 1, closer than the table of image 0 is: it must not be
    // a match candidate.
    oracle_ = {"oracle", {Rows({{1, 0, 0, 0}, {0, 0, 1, 0.5f}, {0, 0, 1, 0}, {1, 0, 0, 0}}),
                          Rows({{1, 0, 0, 0}, {0, 0, 1, 0}})}};
    categories_ = {{1, "chair"}, {2, "chair"}, {3, "table"}};
  }
  std::vector<FrameObservation> obs_;
  std::vector<cv::Mat> gts_;
  AssociationDescriptorSet oracle_;
  std::map<int, std::string> categories_;
  AssociationEvalOptions options_;
};

TEST_F(HandBuilt, LookalikeInstancesHalveInstanceAccuracyOnly) {
  const auto r = EvaluateAssociation(obs_, gts_, categories_, {oracle_}, options_);
  EXPECT_EQ(r.images, 2u);
  EXPECT_EQ(r.segments_total, 6u);
  EXPECT_EQ(r.segments_small, 1u);
  EXPECT_EQ(r.segments_unassigned, 1u);
  EXPECT_EQ(r.segments, 4u);
  EXPECT_EQ(r.instances, 3u);
  EXPECT_EQ(r.categories, 2u);
  EXPECT_EQ(r.segments_matchable, 2u);  // only the table is seen in both images
  ASSERT_EQ(r.descriptors.size(), 1u);
  const auto& d = r.descriptors[0];
  EXPECT_EQ(d.descriptor, "oracle");
  // Chair 1 matches chair 2 and back (same category, other instance); the
  // tables match each other.
  EXPECT_DOUBLE_EQ(d.instance_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(d.category_accuracy, 1.0);
  ASSERT_EQ(d.matches.size(), 4u);
  EXPECT_EQ(d.matches[0].instance, 1);
  EXPECT_EQ(d.matches[0].match_instance, 2);
  EXPECT_DOUBLE_EQ(d.matches[1].iou, 0.5);
  EXPECT_EQ(d.matches[3].match_image, 0u);
  EXPECT_EQ(d.matches[3].match_segment, 1u);  // the table, not the unassigned box
}

// The map's inter-image edges (Eq. 1 on the observations' descriptors),
// judged only where both ends are evaluated segments.
TEST_F(HandBuilt, InterEdgesAreJudgedByTheInstancesOfBothEnds) {
  obs_[0].descriptors = oracle_.per_image[0];
  obs_[1].descriptors = oracle_.per_image[1];
  const auto r = EvaluateAssociation(obs_, gts_, categories_, {oracle_}, options_);
  // chair 1 -> chair 2 (judged, another instance); the half table is under
  // theta; the unassigned box -> the table and the small sliver -> chair 2
  // are not judged.
  EXPECT_EQ(r.edges.total, 3u);
  EXPECT_EQ(r.edges.judged, 1u);
  EXPECT_EQ(r.edges.correct, 0u);
  EXPECT_DOUBLE_EQ(r.edges.precision, 0.0);
  // Lowering theta adds half table -> table: judged and right.
  options_.build.graph.inter_threshold = 0.85f;
  const auto lower = EvaluateAssociation(obs_, gts_, categories_, {oracle_}, options_);
  EXPECT_EQ(lower.edges.total, 4u);
  EXPECT_EQ(lower.edges.judged, 2u);
  EXPECT_EQ(lower.edges.correct, 1u);
  EXPECT_DOUBLE_EQ(lower.edges.precision, 0.5);
  EXPECT_DOUBLE_EQ(lower.edges.correct_per_segment, 0.25);  // of 4 evaluated segments
}

TEST_F(HandBuilt, SeveralDescriptorTypesAndTies) {
  // A constant descriptor: every neighbour ties, the first candidate of the
  // other image wins (image 0: the chair; image 1: chair 2).
  AssociationDescriptorSet flat{"flat", {Matrix::Ones(4, 4), Matrix::Ones(2, 4)}};
  for (auto& m : flat.per_image) NormalizeRows(m);
  const auto r = EvaluateAssociation(obs_, gts_, categories_, {oracle_, flat}, options_);
  ASSERT_EQ(r.descriptors.size(), 2u);
  EXPECT_EQ(r.descriptors[1].descriptor, "flat");
  EXPECT_DOUBLE_EQ(r.descriptors[1].instance_accuracy, 0.0);
  EXPECT_DOUBLE_EQ(r.descriptors[1].category_accuracy, 0.5);
  // A stricter IoU leaves the half table out.
  options_.min_iou = 0.6;
  EXPECT_EQ(EvaluateAssociation(obs_, gts_, categories_, {oracle_}, options_).segments, 3u);
}

TEST_F(HandBuilt, BadInputThrows) {
  EXPECT_THROW(EvaluateAssociation({obs_[0]}, {gts_[0]}, categories_, {}, options_), Error);
  EXPECT_THROW(EvaluateAssociation(obs_, {gts_[0]}, categories_, {oracle_}, options_), Error);
  AssociationDescriptorSet short_set{"short", {Matrix::Ones(3, 4), Matrix::Ones(2, 4)}};
  EXPECT_THROW(EvaluateAssociation(obs_, gts_, categories_, {short_set}, options_), Error);
  try {
    EvaluateAssociation(obs_, gts_, {{1, "chair"}, {3, "table"}}, {oracle_}, options_);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("instance id 2"), std::string::npos) << e.what();
  }
  options_.min_iou = 2;
  EXPECT_THROW(EvaluateAssociation(obs_, gts_, categories_, {oracle_}, options_), Error);
}

// --- Synthetic images through the whole pipeline (segment, describe). ---

struct Shape {
  int instance;
  cv::Scalar color;  // BGR
  int kind;          // 0 box, 1 disc, 2 striped box
};

void DrawShape(cv::Mat& img, cv::Mat& ids, const Shape& s, cv::Point at, int size) {
  cv::Mat m = cv::Mat::zeros(img.size(), CV_8U);
  if (s.kind == 1) cv::circle(m, at, size / 2, cv::Scalar(255), cv::FILLED);
  else m(cv::Rect(at.x - size / 2, at.y - size / 2, size, size)).setTo(255);
  img.setTo(s.color, m);
  if (s.kind == 2)  // dark stripes inside the box, same instance
    for (int y = at.y - size / 2; y < at.y + size / 2; y += 8)
      img(cv::Rect(at.x - size / 2, y, size, 3)).setTo(s.color * 0.45);
  ids.setTo(s.instance, m);
}

// Writes DIR/images, DIR/instances (16-bit) and DIR/categories.json.
void WriteSet(const fs::path& dir, const std::vector<std::vector<std::pair<Shape, cv::Rect>>>& images,
              const std::map<int, std::string>& categories) {
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "instances");
  for (std::size_t i = 0; i < images.size(); ++i) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(128, 128, 128)), ids = cv::Mat::zeros(240, 320, CV_32S);
    for (const auto& [shape, place] : images[i]) DrawShape(img, ids, shape, {place.x, place.y}, place.width);
    const std::string stem = "view" + std::to_string(i);
    cv::imwrite((dir / "images" / (stem + ".png")).string(), img);
    cv::Mat ids16;
    ids.convertTo(ids16, CV_16U);
    cv::imwrite((dir / "instances" / (stem + ".png")).string(), ids16);
  }
  std::ofstream f(dir / "categories.json");
  f << "{";
  bool first = true;
  for (const auto& [id, cat] : categories) f << (first ? "" : ",") << "\"" << id << "\": \"" << cat << "\"", first = false;
  f << "}";
}

TEST(AssociationPipeline, DistinctObjectsAreAllRecognized) {
  testing::TempDir tmp;
  const Shape red{1, {40, 40, 220}, 0}, blue{2, {220, 90, 30}, 1}, green{3, {60, 200, 60}, 2},
      yellow{4, {30, 210, 230}, 1};
  // Each object in three views at other places and sizes.
  WriteSet(tmp.path(),
           {{{red, {60, 60, 50, 0}}, {blue, {200, 70, 60, 0}}, {green, {90, 170, 56, 0}}, {yellow, {250, 180, 44, 0}}},
            {{red, {250, 60, 44, 0}}, {blue, {80, 160, 54, 0}}, {green, {170, 90, 60, 0}}, {yellow, {60, 60, 50, 0}}},
            {{red, {160, 180, 56, 0}}, {blue, {60, 60, 48, 0}}, {green, {250, 70, 50, 0}}, {yellow, {170, 80, 56, 0}}}},
           {{1, "box"}, {2, "ball"}, {3, "poster"}, {4, "lamp"}});
  const auto r = EvaluateAssociationDataset(tmp.path().string(), {});
  EXPECT_EQ(r.images, 3u);
  EXPECT_EQ(r.segments, 12u);  // four objects in three views, one segment each
  EXPECT_EQ(r.instances, 4u);
  ASSERT_EQ(r.descriptors.size(), 1u);
  EXPECT_EQ(r.descriptors[0].descriptor, AssociationDescriptorName({}));
  EXPECT_DOUBLE_EQ(r.descriptors[0].instance_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.descriptors[0].category_accuracy, 1.0);
}

TEST(AssociationPipeline, LookalikeChairsGiveHalfInstanceFullCategory) {
  testing::TempDir tmp;
  // Chairs 1 (view 0) and 2 (view 1) look the same; the table 3 is in both.
  const Shape chair1{1, {40, 40, 220}, 0}, chair2{2, {40, 40, 220}, 0}, table{3, {220, 90, 30}, 1};
  WriteSet(tmp.path(), {{{chair1, {80, 80, 60, 0}}, {table, {220, 150, 70, 0}}},
                        {{chair2, {230, 90, 60, 0}}, {table, {100, 160, 64, 0}}}},
           {{1, "chair"}, {2, "chair"}, {3, "table"}});
  const auto r = EvaluateAssociationDataset(tmp.path().string(), {});
  EXPECT_EQ(r.segments, 4u);
  EXPECT_EQ(r.categories, 2u);
  EXPECT_DOUBLE_EQ(r.descriptors[0].instance_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(r.descriptors[0].category_accuracy, 1.0);
}

TEST(AssociationPipeline, SmallSegmentsAreNotEvaluated) {
  testing::TempDir tmp;
  const Shape big1{1, {40, 40, 220}, 0}, tiny{2, {220, 90, 30}, 0};
  WriteSet(tmp.path(), {{{big1, {80, 80, 60, 0}}, {tiny, {220, 150, 8, 0}}},
                        {{big1, {200, 100, 60, 0}}, {tiny, {60, 180, 8, 0}}}},
           {{1, "box"}, {2, "box"}});
  AssociationEvalOptions o;
  o.build.segmenter.min_area_fraction = 0;  // the segmenter keeps the 64 px boxes
  const auto r = EvaluateAssociationDataset(tmp.path().string(), o);
  EXPECT_EQ(r.segments, 2u);  // 64 px (a few more with blur) is under 0.2% of 76800 px
  EXPECT_GE(r.segments_small, 2u);
  EXPECT_DOUBLE_EQ(r.descriptors[0].instance_accuracy, 1.0);
}

TEST(AssociationPipeline, DemoSequenceSmokeTest) {
  testing::TempDir tmp;
  simulation::DemoSequenceOptions demo;
  demo.frames = 8;
  const auto images = simulation::RenderDemoSequence(demo);
  const auto ids = simulation::RenderDemoInstanceMasks(demo);
  fs::create_directories(tmp.path() / "images");
  fs::create_directories(tmp.path() / "instances");
  for (std::size_t i = 0; i < images.size(); ++i) {
    cv::imwrite(tmp.File("images/f" + std::to_string(i) + ".png"), images[i]);
    cv::Mat ids16;
    ids[i].convertTo(ids16, CV_16U);
    cv::imwrite(tmp.File("instances/f" + std::to_string(i) + ".png"), ids16);
  }
  {
    std::ofstream f(tmp.File("categories.json"));
    f << "{";
    for (int k = 1; k <= demo.objects; ++k) f << (k > 1 ? "," : "") << "\"" << k << "\": \"kind" << k % 3 << "\"";
    f << "}";
  }
  const auto r = EvaluateAssociationDataset(tmp.path().string(), {}, {}, 2);
  std::printf("demo: %zu segments of %zu instances, instance acc %.3f, category acc %.3f\n", r.segments,
              r.instances, r.descriptors[0].instance_accuracy, r.descriptors[0].category_accuracy);
  EXPECT_GT(r.segments, 40u);
  EXPECT_GT(r.instances, 5u);
  EXPECT_GT(r.segments_unassigned, 0u);  // wall and floor segments
  // Consecutive views of the same objects: most segments find their object.
  EXPECT_GT(r.descriptors[0].instance_accuracy, 0.6);
  EXPECT_GE(r.descriptors[0].category_accuracy, r.descriptors[0].instance_accuracy);
}

TEST(AssociationDataset, BadFoldersNameTheFile) {
  testing::TempDir tmp;
  auto message = [&](const std::string& dir) {
    try {
      EvaluateAssociationDataset(dir, {});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(tmp.File("nope")).find("nope"), std::string::npos);
  const Shape a{1, {40, 40, 220}, 0};
  WriteSet(tmp.path(), {{{a, {80, 80, 60, 0}}}, {{a, {200, 100, 60, 0}}}}, {{1, "box"}});
  fs::remove(tmp.path() / "instances" / "view1.png");
  EXPECT_NE(message(tmp.path().string()).find("view1.png"), std::string::npos);
  cv::imwrite((tmp.path() / "instances" / "view1.png").string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(1)));
  EXPECT_NE(message(tmp.path().string()).find("single-channel"), std::string::npos);
  cv::imwrite((tmp.path() / "instances" / "view1.png").string(), cv::Mat(24, 32, CV_8U, cv::Scalar::all(1)));
  EXPECT_NE(message(tmp.path().string()).find("32x24"), std::string::npos);
  std::ofstream(tmp.File("categories.json")) << "{\"x\": \"box\"}";
  EXPECT_NE(message(tmp.path().string()).find("categories.json"), std::string::npos);
}

}  // namespace
}  // namespace robohop
