// Panorama geometry: view pixels <-> directions <-> panorama pixels.
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/pano/pano.h"

namespace robohop {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Unit direction: X right (lon 90), Y down, Z forward (lon 0).
cv::Vec3d Direction(LonLat d) {
  const double lon = d.lon_deg * kDeg, lat = d.lat_deg * kDeg;
  return {std::cos(lat) * std::sin(lon), -std::sin(lat), std::cos(lat) * std::cos(lon)};
}

LonLat FromDirection(const cv::Vec3d& v) {
  LonLat out;
  out.lon_deg = WrapDegrees(std::atan2(v[0], v[2]) / kDeg);
  out.lat_deg = std::atan2(-v[1], std::hypot(v[0], v[2])) / kDeg;
  return out;
}

}  // namespace

double PanoView::FocalPx() const { return 0.5 * width / std::tan(0.5 * fov_deg * kDeg); }

double WrapDegrees(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w < 0) w += 360.0;
  return w >= 360.0 ? 0.0 : w;  // fmod of a tiny negative can round to 360
}

LonLat ViewPixelToLonLat(const PanoView& v, cv::Point2d p) {
  const double f = v.FocalPx();
  const double a = (p.x - 0.5 * v.width) / f, b = (p.y - 0.5 * v.height) / f;
  const double cp = std::cos(v.pitch_deg * kDeg), sp = std::sin(v.pitch_deg * kDeg);
  const double cy = std::cos(v.yaw_deg * kDeg), sy = std::sin(v.yaw_deg * kDeg);
  // Pitch about the camera's x axis, then yaw about the vertical.
  const double x1 = a, y1 = b * cp - sp, z1 = b * sp + cp;
  return FromDirection({x1 * cy + z1 * sy, y1, -x1 * sy + z1 * cy});
}

std::optional<cv::Point2d> LonLatToViewPixel(const PanoView& v, LonLat d) {
  const cv::Vec3d w = Direction(d);
  const double cp = std::cos(v.pitch_deg * kDeg), sp = std::sin(v.pitch_deg * kDeg);
  const double cy = std::cos(v.yaw_deg * kDeg), sy = std::sin(v.yaw_deg * kDeg);
  const double x1 = w[0] * cy - w[2] * sy, z1 = w[0] * sy + w[2] * cy, y1 = w[1];
  const double b = cp * y1 + sp * z1, z = -sp * y1 + cp * z1;
  if (z <= 1e-9) return std::nullopt;
  const double f = v.FocalPx();
  return cv::Point2d(0.5 * v.width + f * x1 / z, 0.5 * v.height + f * b / z);
}

cv::Point2d LonLatToPanoPixel(LonLat d, cv::Size pano) {
  return {WrapDegrees(d.lon_deg) / 360.0 * pano.width, (90.0 - d.lat_deg) / 180.0 * pano.height};
}

LonLat PanoPixelToLonLat(cv::Point2d p, cv::Size pano) {
  return {WrapDegrees(360.0 * p.x / pano.width), 90.0 - 180.0 * p.y / pano.height};
}

cv::Mat RenderPanoView(const cv::Mat& pano, const PanoView& view) {
  Require(!pano.empty(), "RenderPanoView: the panorama is empty");
  Require(view.width > 0 && view.height > 0 && view.fov_deg > 0 && view.fov_deg < 180,
          "RenderPanoView: the view needs a positive size and a field of view in (0, 180)");
  // Reads only the panorama pixels the view needs (issue 24: padding the
  // whole panorama per view took seconds on 4096 x 2048 and minutes on
  // 12000 x 6000). cv::remap's bilinear read of (x, y) takes columns
  // floor(x), floor(x) + 1 and rows floor(y), floor(y) + 1 (fixed point,
  // 1/32 pixel). Rows clamp at the poles (BORDER_REPLICATE); a read across
  // the seam (column -1 or W) wraps: those pixels are read from a two-column
  // strip [column W - 1 | column 0]. The coordinates are those the earlier
  // version used on a panorama padded by kPad wrapped columns and replicated
  // rows, shifted back exactly (float subtraction of small integers), so
  // every pixel is the same as before.
  constexpr int kPad = 2;
  const cv::Size size = pano.size();
  const int w = size.width;
  cv::Mat map_x(view.height, view.width, CV_32F), map_y(view.height, view.width, CV_32F);
  std::vector<cv::Point> seam;  // view pixels whose read crosses the seam
  std::vector<cv::Point2f> seam_at;
  for (int j = 0; j < view.height; ++j) {
    float* mx = map_x.ptr<float>(j);
    float* my = map_y.ptr<float>(j);
    for (int i = 0; i < view.width; ++i) {
      const cv::Point2d p = LonLatToPanoPixel(ViewPixelToLonLat(view, {i + 0.5, j + 0.5}), size);
      const float padded_x = static_cast<float>(p.x - 0.5 + kPad);
      const float padded_y = static_cast<float>(p.y - 0.5 + kPad);
      mx[i] = padded_x - static_cast<float>(kPad);
      my[i] = padded_y - static_cast<float>(kPad);
      // The column remap reads first, as it computes it.
      const int column = (cvRound(padded_x * cv::INTER_TAB_SIZE) >> cv::INTER_BITS) - kPad;
      if (column == -1 || column == w - 1) {
        seam.emplace_back(i, j);
        // Strip column 0 is panorama column W - 1 (padded column 1, or W + 1).
        seam_at.emplace_back(padded_x - static_cast<float>(column == -1 ? 1 : w + 1), my[i]);
      }
    }
  }
  cv::Mat out;
  cv::remap(pano, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (!seam.empty()) {
    cv::Mat strip;
    cv::hconcat(pano.col(w - 1), pano.col(0), strip);
    const cv::Mat at(1, static_cast<int>(seam_at.size()), CV_32FC2, seam_at.data());
    cv::Mat values;
    cv::remap(strip, values, at, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    const std::size_t bytes = out.elemSize();
    for (std::size_t k = 0; k < seam.size(); ++k)
      std::memcpy(out.ptr(seam[k].y, seam[k].x), values.ptr(0, static_cast<int>(k)), bytes);
  }
  return out;
}

void PanoToViewMaps(const PanoView& view, cv::Size pano, cv::Mat* map_x, cv::Mat* map_y) {
  Require(pano.width > 0 && pano.height > 0, "PanoToViewMaps: the panorama size is empty");
  map_x->create(pano, CV_32F);
  map_y->create(pano, CV_32F);
  for (int y = 0; y < pano.height; ++y) {
    float* mx = map_x->ptr<float>(y);
    float* my = map_y->ptr<float>(y);
    for (int x = 0; x < pano.width; ++x) {
      const auto p = LonLatToViewPixel(view, PanoPixelToLonLat({x + 0.5, y + 0.5}, pano));
      mx[x] = p ? static_cast<float>(p->x - 0.5) : -1.f;
      my[x] = p ? static_cast<float>(p->y - 0.5) : -1.f;
    }
  }
}

}  // namespace robohop
