// Torch-free tests of FastSAM's YOLOv8-seg decoding (ultralytics semantics).
#include <gtest/gtest.h>

#include "robohop/models/fastsam_decode.h"

namespace robohop::models::fastsam {
namespace {

TEST(FastSamLetterbox, AsUltralytics) {
  Letterbox a = ComputeLetterbox(480, 640, 640);
  EXPECT_EQ(a.new_w, 640);
  EXPECT_EQ(a.new_h, 480);
  EXPECT_EQ(a.left, 0);
  EXPECT_EQ(a.top, 80);
  // 100 x 301 at 64: r = 64/301, new 64 x round(21.26) = 21, dh = 21.5:
  // top round(21.4) = 21, bottom round(21.6) = 22.
  Letterbox b = ComputeLetterbox(100, 301, 64);
  EXPECT_EQ(b.new_h, 21);
  EXPECT_EQ(b.top, 21);
  cv::Mat img(100, 301, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat boxed = ApplyLetterbox(img, b);
  EXPECT_EQ(boxed.size(), cv::Size(64, 64));
  EXPECT_EQ(boxed.at<cv::Vec3b>(0, 0), cv::Vec3b(114, 114, 114));
  EXPECT_EQ(boxed.at<cv::Vec3b>(63, 0), cv::Vec3b(114, 114, 114));
  EXPECT_EQ(boxed.at<cv::Vec3b>(21, 0), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(boxed.at<cv::Vec3b>(41, 63), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(boxed.at<cv::Vec3b>(42, 63), cv::Vec3b(114, 114, 114));
}

// [4 + nc + nm, N] with nc = 1, nm = 2.
std::vector<float> Preds(const std::vector<std::array<float, 7>>& anchors) {
  const int n = static_cast<int>(anchors.size());
  std::vector<float> p(7 * n);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 7; ++c) p[c * n + i] = anchors[i][c];
  return p;
}

TEST(FastSamDecode, ConfidenceNmsAndMaxDet) {
  const auto p = Preds({{10, 10, 10, 10, 0.7f, 1, 0},
                        {11, 10, 10, 10, 0.8f, 0, 1},   // IoU with 0: 90/110 = 0.82
                        {40, 40, 4, 6, 0.5f, 0, 0},     // exactly conf: dropped (> conf)
                        {40, 40, 4, 6, 0.55f, 0, 0}});
  auto d = DecodePredictions(p.data(), 7, 4, 1, 0.5, 0.9, 300);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_FLOAT_EQ(d[0].score, 0.8f);  // sorted by score
  EXPECT_EQ(d[0].box, (std::array<float, 4>{6, 5, 16, 15}));
  EXPECT_EQ(d[0].coeffs, (std::vector<float>{0, 1}));
  EXPECT_EQ(DecodePredictions(p.data(), 7, 4, 1, 0.5, 0.8, 300).size(), 2u);
  EXPECT_EQ(DecodePredictions(p.data(), 7, 4, 1, 0.75, 0.9, 300).size(), 1u);
  EXPECT_EQ(DecodePredictions(p.data(), 7, 4, 1, 0.5, 0.9, 2).size(), 2u);
}

TEST(FastSamDecode, MaskCroppedToBoxAtProtoResolution) {
  // 2 protos 4x4: proto 0 = +10, proto 1 = -10; input 16 x 16.
  std::vector<float> protos(2 * 16);
  for (int i = 0; i < 16; ++i) {
    protos[i] = 10.f;
    protos[16 + i] = -10.f;
  }
  Detection d;
  d.box = {4, 4, 12, 8};  // proto cells x 1..2, y 1
  d.coeffs = {1, 0};
  const cv::Mat m = ProcessMask(protos.data(), 2, 4, 4, d, 16, 16);
  // x4 bilinear of the 2x1 block of ~1: rows 4..7 x cols 4..11, except the
  // corners (weight 0.625 * 0.625 < 0.5).
  EXPECT_EQ(cv::countNonZero(m), 8 * 4 - 4);
  EXPECT_EQ(m.at<std::uint8_t>(4, 4), 0);
  EXPECT_EQ(m.at<std::uint8_t>(4, 5), 1);
  EXPECT_EQ(m.at<std::uint8_t>(5, 4), 1);
  EXPECT_EQ(m.at<std::uint8_t>(6, 11), 1);
  EXPECT_EQ(m.at<std::uint8_t>(8, 8), 0);
  EXPECT_EQ(m.at<std::uint8_t>(5, 12), 0);
  d.coeffs = {0, 1};  // sigmoid(-10) < 0.5 everywhere
  EXPECT_EQ(cv::countNonZero(ProcessMask(protos.data(), 2, 4, 4, d, 16, 16)), 0);
}

TEST(FastSamDecode, UndoLetterboxDropsPaddingAndScales) {
  const Letterbox lb = ComputeLetterbox(64, 128, 64);  // gain 0.5, top 16
  cv::Mat m(64, 64, CV_8U, cv::Scalar(0));
  m(cv::Rect(10, 20, 8, 4)).setTo(1);
  m(cv::Rect(0, 0, 64, 16)).setTo(1);  // padding: must vanish
  const cv::Mat out = UndoLetterbox(m, lb, 64, 128);
  EXPECT_EQ(out.size(), cv::Size(128, 64));
  EXPECT_EQ(cv::countNonZero(out), 16 * 8);
  EXPECT_EQ(out.at<std::uint8_t>(8, 20), 1);
  EXPECT_EQ(out.at<std::uint8_t>(15, 35), 1);
  EXPECT_EQ(out.at<std::uint8_t>(16, 35), 0);
}

}  // namespace
}  // namespace robohop::models::fastsam
