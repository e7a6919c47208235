// Keypoint detection, verified matching and segment links (see keypoints.h).
#include "robohop/keypoints/keypoints.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop::keypoints {

bool KeypointOptions::IsValid(std::string* error) const {
  return fields::CheckRanges(*this, error);  // the declared ranges and choices (Describe); no cross-field rule
}

namespace {

int DescriptorBytesOf(KeypointMethod method) { return method == KeypointMethod::kOrb ? 32 : 128; }

// Label image: the index of the smallest segment holding each pixel, -1 for
// none. Painted from the run lengths (column-major), largest segment first.
cv::Mat SegmentLabels(const std::vector<Segment>& segments, cv::Size size) {
  cv::Mat labels(size, CV_32S, cv::Scalar(-1));
  std::vector<int> order(segments.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return segments[a].area > segments[b].area; });
  const std::size_t total = static_cast<std::size_t>(size.width) * size.height;
  for (int s : order) {
    const RleMask& m = segments[s].mask;
    Require(m.width == size.width && m.height == size.height,
            "keypoints: segment " + std::to_string(s) + " has a " + std::to_string(m.width) + "x" +
                std::to_string(m.height) + " mask for a " + std::to_string(size.width) + "x" +
                std::to_string(size.height) + " image");
    std::size_t p = 0;
    for (std::size_t r = 0; r < m.counts.size() && p < total; ++r) {
      const std::size_t end = std::min(total, p + m.counts[r]);
      if (r % 2 == 1)
        for (std::size_t q = p; q < end; ++q)
          labels.at<int>(static_cast<int>(q % size.height), static_cast<int>(q / size.height)) = s;
      p = end;
    }
  }
  return labels;
}

// The descriptors as OpenCV rows in the method's matching space: bytes
// (ORB, Hamming), floats (SIFT, L2) or Hellinger-mapped floats (RootSIFT).
cv::Mat MatchingRows(const FrameKeypoints& k, KeypointMethod method) {
  const cv::Mat bytes(static_cast<int>(k.size()), k.descriptor_bytes, CV_8U,
                      const_cast<std::uint8_t*>(k.descriptors.data()));
  if (method == KeypointMethod::kOrb) return bytes;
  cv::Mat rows;
  bytes.convertTo(rows, CV_32F);
  if (method == KeypointMethod::kRootSift) {
    for (int i = 0; i < rows.rows; ++i) {
      cv::Mat row = rows.row(i);
      const double l1 = cv::norm(row, cv::NORM_L1);
      if (l1 > 0) row /= l1;
      cv::sqrt(row, row);
    }
  }
  return rows;
}

}  // namespace

FrameKeypoints Detect(const cv::Mat& image_bgr, const std::vector<Segment>& segments,
                      const KeypointOptions& options) {
  RequireValid(options, "invalid keypoint options");
  Require(!image_bgr.empty() && image_bgr.depth() == CV_8U &&
              (image_bgr.channels() == 1 || image_bgr.channels() == 3),
          "keypoints: expected a non-empty 8-bit grey or BGR image");
  FrameKeypoints out;
  if (!options.enabled()) return out;
  cv::Mat grey;
  if (image_bgr.channels() == 3)
    cv::cvtColor(image_bgr, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image_bgr;
  cv::Ptr<cv::Feature2D> detector;
  if (options.method == KeypointMethod::kOrb)
    detector = cv::ORB::create(options.max_keypoints);
  else
    detector = cv::SIFT::create(options.max_keypoints, 3, 0.04, 10, 1.6, CV_8U);
  std::vector<cv::KeyPoint> points;
  cv::Mat descriptors;
  detector->detectAndCompute(grey, cv::noArray(), points, descriptors);
  // SIFT keeps slightly more than nfeatures on ties of the response.
  const std::size_t n = std::min(points.size(), static_cast<std::size_t>(options.max_keypoints));
  if (n == 0) return out;
  Require(descriptors.type() == CV_8U && descriptors.cols == DescriptorBytesOf(options.method),
          "keypoints: unexpected descriptor layout from OpenCV");
  const cv::Mat labels = SegmentLabels(segments, grey.size());
  out.descriptor_bytes = descriptors.cols;
  out.x.reserve(n);
  out.y.reserve(n);
  out.segment.reserve(n);
  out.descriptors.resize(n * static_cast<std::size_t>(out.descriptor_bytes));
  for (std::size_t i = 0; i < n; ++i) {
    const float x = std::clamp(points[i].pt.x, 0.f, static_cast<float>(grey.cols));
    const float y = std::clamp(points[i].pt.y, 0.f, static_cast<float>(grey.rows));
    out.x.push_back(x);
    out.y.push_back(y);
    const int col = std::min(grey.cols - 1, static_cast<int>(x));
    const int row = std::min(grey.rows - 1, static_cast<int>(y));
    out.segment.push_back(labels.at<int>(row, col));
    std::copy_n(descriptors.ptr<std::uint8_t>(static_cast<int>(i)), out.descriptor_bytes,
                out.descriptors.data() + i * out.descriptor_bytes);
  }
  return out;
}

FrameMatches MatchFrames(const FrameKeypoints& a, const FrameKeypoints& b, const KeypointOptions& options) {
  RequireValid(options, "invalid keypoint options");
  FrameMatches out;
  if (!options.enabled() || a.empty() || b.empty()) return out;
  const int expected = DescriptorBytesOf(options.method);
  Require(a.descriptor_bytes == expected && b.descriptor_bytes == expected,
          "keypoints: descriptors of " + std::to_string(a.descriptor_bytes) + " and " +
              std::to_string(b.descriptor_bytes) + " bytes cannot be matched as " + fields::NameOf(options.method) + " (" +
              std::to_string(expected) + " bytes)");
  Require(a.descriptors.size() == a.size() * expected && b.descriptors.size() == b.size() * expected,
          "keypoints: descriptor bytes do not match the keypoint counts");
  const cv::Mat da = MatchingRows(a, options.method), db = MatchingRows(b, options.method);
  cv::BFMatcher matcher(options.method == KeypointMethod::kOrb ? cv::NORM_HAMMING : cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(da, db, knn, 2);
  std::vector<int> back;
  if (options.mutual) {
    std::vector<cv::DMatch> reverse;
    matcher.match(db, da, reverse);
    back.assign(b.size(), -1);
    for (const cv::DMatch& m : reverse) back[m.queryIdx] = m.trainIdx;
  }
  std::vector<std::pair<int, int>> tentative;
  for (const auto& nn : knn) {
    if (nn.empty()) continue;
    if (nn.size() >= 2 && !(nn[0].distance < options.ratio * nn[1].distance)) continue;
    if (options.mutual && back[nn[0].trainIdx] != nn[0].queryIdx) continue;
    tentative.emplace_back(nn[0].queryIdx, nn[0].trainIdx);
  }
  out.tentative = static_cast<int>(tentative.size());
  if (out.tentative < options.min_inliers) return out;
  if (options.model == VerificationModel::kNone) {
    out.matches = std::move(tentative);
    return out;
  }
  std::vector<cv::Point2f> pa, pb;
  for (const auto& [i, j] : tentative) {
    pa.emplace_back(a.x[i], a.y[i]);
    pb.emplace_back(b.x[j], b.y[j]);
  }
  std::vector<std::uint8_t> inlier;
  cv::Mat model;
  if (options.model == VerificationModel::kHomography)
    model = cv::findHomography(pa, pb, cv::RANSAC, options.ransac_px, inlier, 2000, options.ransac_confidence);
  else
    model = cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, options.ransac_px, options.ransac_confidence, inlier);
  if (model.empty() || inlier.size() != tentative.size()) return out;
  std::vector<std::pair<int, int>> verified;
  for (std::size_t k = 0; k < tentative.size(); ++k)
    if (inlier[k]) verified.push_back(tentative[k]);
  if (static_cast<int>(verified.size()) >= options.min_inliers) out.matches = std::move(verified);
  return out;
}

std::vector<SegmentLink> LinkSegments(const FrameKeypoints& a, const FrameKeypoints& b,
                                      const FrameMatches& matches, const KeypointOptions& options) {
  RequireValid(options, "invalid keypoint options");
  std::vector<SegmentLink> out;
  if (matches.matches.empty()) return out;
  auto counts = [](const FrameKeypoints& k) {
    std::map<int, int> c;
    for (std::int32_t s : k.segment)
      if (s >= 0) ++c[s];
    return c;
  };
  const std::map<int, int> na = counts(a), nb = counts(b);
  std::map<std::pair<int, int>, int> shared;
  for (const auto& [i, j] : matches.matches) {
    Require(i >= 0 && static_cast<std::size_t>(i) < a.size() && j >= 0 && static_cast<std::size_t>(j) < b.size(),
            "keypoints: a match names a keypoint out of range");
    const int sa = a.segment[i], sb = b.segment[j];
    if (sa >= 0 && sb >= 0) ++shared[{sa, sb}];
  }
  for (const auto& [pair, count] : shared) {  // sorted by (a, b)
    if (count < options.min_shared) continue;
    const double score = static_cast<double>(count) / std::min(na.at(pair.first), nb.at(pair.second));
    if (score < options.min_score) continue;
    if (!out.empty() && out.back().a == pair.first) {
      SegmentLink& best = out.back();
      if (count > best.shared || (count == best.shared && score > best.score)) best = {pair.first, pair.second, count, score};
      continue;
    }
    out.push_back({pair.first, pair.second, count, score});
  }
  return out;
}

}  // namespace robohop::keypoints
