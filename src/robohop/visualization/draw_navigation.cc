#include "robohop/visualization/draw_navigation.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/rle.h"

namespace robohop {

cv::Mat DrawNavigationFrame(const cv::Mat& bgr, const navigation::Observation& obs, const navigation::Command& cmd,
                            int max_length, const std::vector<NodeId>& goals) {
  cv::Mat out = bgr.clone();
  cv::Mat overlay = out.clone();
  std::vector<cv::Point> rings;
  for (const navigation::SegmentMatch& m : cmd.matches) {
    if (m.segment >= obs.segments.size()) continue;
    const Segment& s = obs.segments[m.segment];
    const double t = m.path_length < 0 ? 0.0 : std::min(1.0, m.path_length / std::max(1.0, double(max_length)));
    const cv::Scalar colour(0, 255 * (1 - t), 255 * t);
    const cv::Mat mask = DecodeMask(s.mask);
    if (mask.size() == overlay.size()) overlay.setTo(colour, mask);
    const cv::Point centre(int(s.centroid_x), int(s.centroid_y));
    cv::circle(out, centre, 3, colour, cv::FILLED);
    if (std::find(goals.begin(), goals.end(), m.node) != goals.end()) rings.push_back(centre);
  }
  cv::addWeighted(overlay, 0.45, out, 0.55, 0, out);
  for (const cv::Point& c : rings) {
    cv::circle(out, c, 12, {255, 255, 255}, 3, cv::LINE_AA);
    cv::circle(out, c, 12, {255, 0, 255}, 1, cv::LINE_AA);
  }
  cv::putText(out, fmt::format("{} v={:.2f} w={:+.2f}", navigation::ControlStateName(cmd.state), cmd.v, cmd.omega),
              {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
  return out;
}

}  // namespace robohop
