// Neural describers and the CLIP text encoder on the tiny test models
// (tools/export/make_test_models.py documents their exact outputs).
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/models/describers.h"
#include "robohop/models/factory.h"
#include "robohop/models/runtime.h"
#include "robohop/models/test_models.h"
#include "robohop/queries/stuff.h"

namespace robohop::models {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const robohop::Error& e) {
    return e.what();
  }
  return "no error";
}

DescriberOptions Options(const std::string& method, const std::string& dir) {
  DescriberOptions o;
  o.method = fields::ParseEnum<DescriberMethod>(method, "method");
  o.model_dir = dir;
  return o;
}

Segment Blob(cv::Size size, std::mt19937& rng) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1), r(3, 12);
  for (int k = 0; k < 3; ++k) cv::circle(m, {x(rng), y(rng)}, r(rng), 255, cv::FILLED);
  return MakeSegment(EncodeMask(m));
}

// Per pixel: the tiny model's feature of the pixel's patch, averaged over
// the mask (no patch weights involved).
Vector ExpectedDino(const cv::Mat& bgr, const Segment& s, int patch) {
  const cv::Mat mask = DecodeMask(s.mask);
  const int gh = bgr.rows / patch, gw = bgr.cols / patch;
  std::vector<cv::Vec3d> means(gh * gw, cv::Vec3d(0, 0, 0));
  for (int y = 0; y < gh * patch; ++y)
    for (int x = 0; x < gw * patch; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      means[(y / patch) * gw + x / patch] += cv::Vec3d(p[2], p[1], p[0]) / (255.0 * patch * patch);
    }
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(5);
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      if (!mask.at<uchar>(y, x)) continue;
      const int cell = (y / patch) * gw + x / patch;
      sum += Eigen::Vector<double, 5>(means[cell][0], means[cell][1], means[cell][2], y / patch, x / patch);
      ++n;
    }
  return (sum / n).normalized().cast<float>();
}

TEST(DinoDescriber, PoolsPatchFeaturesLikeAnIndependentComputation) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  auto d = CreateDescriberAny(Options("dinov2", dir + "/dinov2_tiny"));
  EXPECT_EQ(d->Dim(), 5);
  EXPECT_EQ(d->Name(), "dinov2:tiny_dinov2:1");
  std::mt19937 rng(3);
  cv::Mat image(56, 70, CV_8UC3);
  cv::randu(image, 0, 255);
  std::vector<Segment> segs;
  for (int i = 0; i < 6; ++i) segs.push_back(Blob(image.size(), rng));
  const Matrix got = d->Describe(image, segs, "random");
  ASSERT_EQ(got.rows(), 6);
  for (int i = 0; i < 6; ++i) {
    const Vector want = ExpectedDino(image, segs[i], 14);
    for (int c = 0; c < 5; ++c) EXPECT_NEAR(got(i, c), want(c), 1e-4) << i << " " << c;
  }
}

TEST(DinoDescriber, DinoV1ResizesToItsInputSize) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  auto d = CreateDescriberAny(Options("dino", dir + "/dino_tiny"));
  EXPECT_EQ(d->Name(), "dino:tiny_dino:1");
  // 96x128 image -> 48x64 input (3x4 grid of 16 px); the left half is the
  // only mask, so the pooled column index is the mean of 0 and 1 = 0.5.
  cv::Mat image(96, 128, CV_8UC3, cv::Scalar(0, 0, 255));
  cv::Mat m = cv::Mat::zeros(image.size(), CV_8U);
  m(cv::Rect(0, 0, 64, 96)).setTo(255);
  const Matrix got = d->Describe(image, {MakeSegment(EncodeMask(m))}, "");
  const Vector want = Eigen::Vector<float, 5>(1, 0, 0, 1, 0.5).normalized();
  for (int c = 0; c < 5; ++c) EXPECT_NEAR(got(0, c), want(c), 1e-4) << c;
}

TEST(ModelLoading, WrongKindMissingFileAndNotTorchScript) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  EXPECT_EQ(ErrorOf([&] { CreateDescriberAny(Options("dinov2", dir + "/clip_tiny")); }),
            dir + "/clip_tiny is a clip model, expected dinov2");
  const fs::path broken = fs::temp_directory_path() / ("robohop_broken_" + std::to_string(::getpid()));
  fs::remove_all(broken);
  fs::copy(dir + "/dinov2_tiny", broken);
  std::ofstream(broken / "model.pt") << "not a zip archive";
  const std::string e1 = ErrorOf([&] { CreateDescriberAny(Options("dinov2", broken.string())); });
  EXPECT_NE(e1.find("is not a loadable TorchScript file"), std::string::npos) << e1;
  fs::remove(broken / "model.pt");
  const std::string e2 = ErrorOf([&] { CreateDescriberAny(Options("dinov2", broken.string())); });
  EXPECT_NE(e2.find("missing file"), std::string::npos) << e2;
  fs::remove_all(broken);
}

TEST(ModelLoading, WrongOutputShapeOnAProbeInput) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const fs::path lying = fs::temp_directory_path() / ("robohop_lying_" + std::to_string(::getpid()));
  fs::remove_all(lying);
  fs::copy(dir + "/dinov2_tiny", lying);
  nlohmann::json j;
  std::ifstream(lying / "model.json") >> j;
  j["feature_dim"] = 7;  // the model gives 5
  std::ofstream(lying / "model.json") << j.dump();
  const std::string e = ErrorOf([&] { CreateDescriberAny(Options("dinov2", lying.string())); });
  EXPECT_NE(e.find("wrong output shape on a probe input"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 20, 5], expected [1, 20, 7]"), std::string::npos) << e;
  fs::remove_all(lying);
}

TEST(ModelLoading, CudaRequestedWithoutCuda) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  if (CudaAvailable()) GTEST_SKIP() << "this machine has CUDA";
  DescriberOptions o = Options("clip", dir + "/clip_tiny");
  o.device = Device::kCuda;
  const std::string e = ErrorOf([&] { CreateDescriberAny(o); });
  EXPECT_NE(e.find("--device cuda: no CUDA device"), std::string::npos) << e;
  EXPECT_THROW(CheckDevice(Device::kCuda), robohop::Error);
  EXPECT_NO_THROW(CheckDevice(Device::kCpu));
}

TEST(ClipDescriber, EmbedsTheMaskedCropOfEachSegment) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  auto d = CreateDescriberAny(Options("clip", dir + "/clip_tiny"));
  EXPECT_EQ(d->Name(), "clip:tiny_clip");
  // Grey (the model's mean) image, a red block with a blue block right beside
  // it (inside the red block's padded crop) and a green one far away.
  cv::Mat image(60, 90, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Rect red(20, 20, 20, 20), blue(41, 20, 6, 20), green(70, 5, 15, 15);
  image(red).setTo(cv::Scalar(0, 0, 255));
  image(blue).setTo(cv::Scalar(255, 0, 0));
  image(green).setTo(cv::Scalar(0, 255, 0));
  std::vector<Segment> segs;
  for (const cv::Rect& r : {red, blue, green}) {
    cv::Mat m = cv::Mat::zeros(image.size(), CV_8U);
    m(r).setTo(255);
    segs.push_back(MakeSegment(EncodeMask(m)));
  }
  const Matrix got = d->Describe(image, segs, "");
  ASSERT_EQ(got.rows(), 3);
  const Vector want_red = Eigen::Vector3f(1, -1, -1).normalized();
  const Vector want_blue = Eigen::Vector3f(-1, -1, 1).normalized();
  const Vector want_green = Eigen::Vector3f(-1, 1, -1).normalized();
  EXPECT_GT(got.row(0).dot(want_red), 0.999f);
  EXPECT_GT(got.row(1).dot(want_blue), 0.999f);
  EXPECT_GT(got.row(2).dot(want_green), 0.999f);
}

TEST(ClipTextEncoder, EncodesTokenizedText) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  auto enc = CreateClipTextEncoder(dir + "/clip_tiny");
  EXPECT_EQ(enc->Dim(), 3);
  const Matrix m = enc->Encode({"red", "a Green BLUE!", "sofa"});
  ASSERT_EQ(m.rows(), 3);
  const Vector red = Eigen::Vector3f(1, -1, -1).normalized();
  const Vector green_blue = Eigen::Vector3f(-1, 0, 0);  // (-1,1,-1) + (-1,-1,1), normalized
  const Vector sofa = Eigen::Vector3f(1, 1, -1).normalized();
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m(0, c), red(c), 1e-5);
    EXPECT_NEAR(m(1, c), green_blue(c), 1e-5);
    EXPECT_NEAR(m(2, c), sofa(c), 1e-5);
  }
  EXPECT_EQ(enc->Encode({}).rows(), 0);
}

TEST(StuffRemoval, FlagsWallAndFloorSegmentsWithTheTinyClip) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  auto clip = CreateDescriberAny(Options("clip", dir + "/clip_tiny"));
  auto text = CreateClipTextEncoder(dir + "/clip_tiny");
  cv::Mat image(40, 120, CV_8UC3, cv::Scalar(255, 255, 255));  // white wall
  image(cv::Rect(10, 10, 20, 20)).setTo(cv::Scalar(0, 0, 255));  // red thing
  image(cv::Rect(50, 10, 20, 20)).setTo(cv::Scalar(0, 0, 0));     // black floor
  image(cv::Rect(90, 10, 20, 20)).setTo(cv::Scalar(0, 255, 0));   // green thing
  std::vector<Segment> segs;
  for (const cv::Rect& r : {cv::Rect(10, 10, 20, 20), cv::Rect(50, 10, 20, 20), cv::Rect(90, 10, 20, 20),
                            cv::Rect(0, 0, 120, 5)}) {
    cv::Mat m = cv::Mat::zeros(image.size(), CV_8U);
    m(r).setTo(255);
    segs.push_back(MakeSegment(EncodeMask(m)));
  }
  const Matrix vectors = clip->Describe(image, segs, "");
  StuffOptions o;
  std::vector<std::string> labels = o.labels;
  labels.insert(labels.end(), o.thing_labels.begin(), o.thing_labels.end());
  const std::vector<bool> flags = FlagStuff(vectors, text->Encode(labels), static_cast<int>(o.labels.size()));
  EXPECT_EQ(flags, (std::vector<bool>{false, true, false, true}));
}

}  // namespace
}  // namespace robohop::models
