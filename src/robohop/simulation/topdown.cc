// DrawTopDown: free space light, walls dark, objects in their base colour
// (paintings as thick lines on their wall), trajectories as coloured
// polylines with a circle at the start and a square at the end, the goal
// object ringed.
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::simulation {

cv::Mat DrawTopDown(const World& world, const std::vector<std::vector<Pose2D>>& trajectories,
                    double pixels_per_m, int goal_instance) {
  Require(pixels_per_m > 0 && pixels_per_m <= 400, "top view: pixels_per_m must be in (0, 400]");
  const cv::Point2d o = world.Origin();
  const cv::Size2d e = world.Extent();
  const int width = std::max(1, static_cast<int>(std::ceil(e.width * pixels_per_m)));
  const int height = std::max(1, static_cast<int>(std::ceil(e.height * pixels_per_m)));
  Require(static_cast<double>(width) * height <= 64e6, "top view: image too large; lower pixels_per_m");
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(70, 70, 70));
  auto px = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>(std::lround((p.x - o.x) * pixels_per_m)),
                     static_cast<int>(std::lround(height - 1 - (p.y - o.y) * pixels_per_m)));
  };
  auto fill = [&](const cv::Rect2d& r, const cv::Scalar& colour) {
    cv::rectangle(image, px({r.x, r.y}), px({r.x + r.width, r.y + r.height}), colour, cv::FILLED);
  };
  for (const cv::Rect2d& r : world.rooms()) fill(r, cv::Scalar(235, 235, 235));
  for (const cv::Rect2d& r : world.passages()) fill(r, cv::Scalar(215, 235, 235));
  for (const World::Wall& w : world.walls()) cv::line(image, px(w.a), px(w.b), cv::Scalar(20, 20, 20), 2);
  for (const SimObject& obj : world.objects()) {
    const cv::Vec3b c = world.LookOf(obj.instance_id).colour;
    const cv::Scalar colour(c[0], c[1], c[2]);
    const cv::Point2d lo = obj.center - obj.half_extent, hi = obj.center + obj.half_extent;
    if (obj.cylinder) {
      cv::circle(image, px(obj.center), std::max(1, static_cast<int>(obj.half_extent.x * pixels_per_m)), colour,
                 cv::FILLED);
    } else if (!obj.blocks_motion) {
      cv::rectangle(image, px(lo), px(hi), colour, std::max(2, static_cast<int>(0.06 * pixels_per_m)));
    } else {
      cv::rectangle(image, px(lo), px(hi), colour, cv::FILLED);
      cv::rectangle(image, px(lo), px(hi), cv::Scalar(40, 40, 40), 1);
    }
  }
  const cv::Scalar palette[] = {{200, 60, 20}, {20, 140, 230}, {40, 170, 40}, {160, 40, 160}, {20, 20, 200}};
  for (std::size_t t = 0; t < trajectories.size(); ++t) {
    const auto& traj = trajectories[t];
    if (traj.empty()) continue;
    const cv::Scalar colour = palette[t % 5];
    for (std::size_t k = 1; k < traj.size(); ++k)
      cv::line(image, px({traj[k - 1].x, traj[k - 1].y}), px({traj[k].x, traj[k].y}), colour, 2, cv::LINE_AA);
    cv::circle(image, px({traj.front().x, traj.front().y}), 5, colour, cv::FILLED);
    const cv::Point end = px({traj.back().x, traj.back().y});
    cv::rectangle(image, end - cv::Point(5, 5), end + cv::Point(5, 5), colour, cv::FILLED);
  }
  for (const SimObject& obj : world.objects()) {
    if (goal_instance == 0 || obj.instance_id != goal_instance) continue;
    const double r = std::hypot(obj.half_extent.x, obj.half_extent.y) + 0.25;
    cv::circle(image, px(obj.center), std::max(3, static_cast<int>(r * pixels_per_m)), cv::Scalar(0, 0, 230),
               std::max(2, static_cast<int>(0.05 * pixels_per_m)), cv::LINE_AA);
  }
  return image;
}

}  // namespace robohop::simulation
