// The unicycle robot (exact arcs in substeps no longer than half a grid cell,
// contact found by bisection) and geodesic distance fields (Dijkstra on the
// inflated occupancy grid, 8-connected, no corner cutting).
#include <algorithm>
#include <cmath>
#include <queue>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {
namespace {

Pose2D Arc(const Pose2D& p, double v, double omega, double dt) {
  Pose2D q;
  q.yaw = p.yaw + omega * dt;
  if (std::abs(omega * dt) < 1e-9) {
    q.x = p.x + v * dt * std::cos(p.yaw);
    q.y = p.y + v * dt * std::sin(p.yaw);
  } else {
    const double r = v / omega;
    q.x = p.x + r * (std::sin(q.yaw) - std::sin(p.yaw));
    q.y = p.y - r * (std::cos(q.yaw) - std::cos(p.yaw));
  }
  return q;
}

constexpr int kDr[8] = {0, 0, 1, -1, 1, 1, -1, -1};
constexpr int kDc[8] = {1, -1, 0, 0, 1, -1, 1, -1};

}  // namespace

bool RobotOptions::IsValid(std::string* error) const {
  if (fields::CheckRanges(*this, error)) return true;
  if (error) *error = "robot " + *error;
  return false;
}

StepResult StepUnicycle(const World& world, const Pose2D& pose, double v, double omega,
                        const RobotOptions& robot) {
  RequireValid(robot, "robot options");
  Require(std::isfinite(v) && std::isfinite(omega), "StepUnicycle: v and omega must be finite");
  v = std::clamp(v, -robot.max_v, robot.max_v);
  omega = std::clamp(omega, -robot.max_omega, robot.max_omega);
  StepResult result;
  result.pose = pose;
  const double length = std::abs(v) * robot.dt;
  const double max_sub = 0.5 * world.options().cell_size;
  const int n = std::max({1, static_cast<int>(std::ceil(length / max_sub)),
                          static_cast<int>(std::ceil(std::abs(omega) * robot.dt / 0.05))});
  const double sub_dt = robot.dt / n;
  Pose2D current = pose;
  bool blocked = length > 0 && !world.IsFree(pose.x, pose.y, robot.radius);
  for (int k = 0; k < n && !blocked; ++k) {
    const Pose2D next = Arc(current, v, omega, sub_dt);
    if (length == 0 || world.IsFree(next.x, next.y, robot.radius)) {
      current = next;
      continue;
    }
    double lo = 0, hi = sub_dt;  // contact by bisection
    for (int it = 0; it < 12; ++it) {
      const double mid = 0.5 * (lo + hi);
      const Pose2D q = Arc(current, v, omega, mid);
      (world.IsFree(q.x, q.y, robot.radius) ? lo : hi) = mid;
    }
    current = Arc(current, v, omega, lo);
    blocked = true;
  }
  result.pose.x = current.x;
  result.pose.y = current.y;
  result.pose.yaw = std::remainder(pose.yaw + omega * robot.dt, 2 * 3.14159265358979323846);
  result.collided = blocked;
  return result;
}

namespace {

// Dijkstra over free cells of `occupancy` from the seeded cells of `dist`.
void Propagate(const cv::Mat& occupancy, double cell, cv::Mat& dist) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  const int rows = dist.rows, cols = dist.cols;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (dist.at<double>(r, c) == 0) queue.push({0.0, r * cols + c});
  const double diagonal = std::sqrt(2.0) * cell;
  while (!queue.empty()) {
    const auto [d, k] = queue.top();
    queue.pop();
    const int r = k / cols, c = k % cols;
    if (d > dist.at<double>(r, c)) continue;
    for (int n = 0; n < 8; ++n) {
      const int rr = r + kDr[n], cc = c + kDc[n];
      if (rr < 0 || cc < 0 || rr >= rows || cc >= cols || occupancy.at<std::uint8_t>(rr, cc)) continue;
      if (n >= 4 && (occupancy.at<std::uint8_t>(r, cc) || occupancy.at<std::uint8_t>(rr, c))) continue;
      const double nd = d + (n >= 4 ? diagonal : cell);
      double& slot = dist.at<double>(rr, cc);
      if (nd < slot) {
        slot = nd;
        queue.push({nd, rr * cols + cc});
      }
    }
  }
}

}  // namespace

GeodesicField GeodesicField::ToPoint(const World& world, cv::Point2d goal, double robot_radius) {
  GeodesicField f;
  f.cell_ = world.options().cell_size;
  f.origin_ = world.Origin();
  const cv::Mat occupancy = world.Occupancy(robot_radius);
  f.dist_ = cv::Mat(occupancy.size(), CV_64F, cv::Scalar(kUnreachable));
  const int c = static_cast<int>(std::floor((goal.x - f.origin_.x) / f.cell_));
  const int r = static_cast<int>(std::floor((goal.y - f.origin_.y) / f.cell_));
  // The goal's cell, or when it is blocked its free 8-neighbours.
  auto free_cell = [&](int rr, int cc) {
    return rr >= 0 && cc >= 0 && rr < occupancy.rows && cc < occupancy.cols && !occupancy.at<std::uint8_t>(rr, cc);
  };
  if (free_cell(r, c)) {
    f.dist_.at<double>(r, c) = 0;
  } else {
    for (int n = 0; n < 8; ++n)
      if (free_cell(r + kDr[n], c + kDc[n])) f.dist_.at<double>(r + kDr[n], c + kDc[n]) = 0;
  }
  Propagate(occupancy, f.cell_, f.dist_);
  return f;
}

GeodesicField GeodesicField::ToObject(const World& world, int instance_id, double robot_radius) {
  const SimObject* object = world.FindObject(instance_id);
  Require(object != nullptr, "GeodesicField::ToObject: no object with instance id " + std::to_string(instance_id));
  GeodesicField f;
  f.cell_ = world.options().cell_size;
  f.origin_ = world.Origin();
  const cv::Mat occupancy = world.Occupancy(robot_radius);
  f.dist_ = cv::Mat(occupancy.size(), CV_64F, cv::Scalar(kUnreachable));
  const double reach = robot_radius + 1.5 * f.cell_;
  for (int r = 0; r < occupancy.rows; ++r)
    for (int c = 0; c < occupancy.cols; ++c) {
      if (occupancy.at<std::uint8_t>(r, c)) continue;
      const double x = f.origin_.x + (c + 0.5) * f.cell_, y = f.origin_.y + (r + 0.5) * f.cell_;
      if (ObjectDistance(*object, x, y) <= reach) f.dist_.at<double>(r, c) = 0;
    }
  Propagate(occupancy, f.cell_, f.dist_);
  return f;
}

bool GeodesicField::StartCell(cv::Point2d p, int* row, int* col, double* dist) const {
  if (dist_.empty() || !std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  const double fc = std::floor((p.x - origin_.x) / cell_), fr = std::floor((p.y - origin_.y) / cell_);
  if (fr < 0 || fc < 0 || fr >= dist_.rows || fc >= dist_.cols) return false;
  const int r = static_cast<int>(fr), c = static_cast<int>(fc);
  *row = r, *col = c, *dist = dist_.at<double>(r, c);
  if (std::isfinite(*dist)) return true;
  for (int n = 0; n < 8; ++n) {  // a blocked cell: its best reachable neighbour
    const int rr = r + kDr[n], cc = c + kDc[n];
    if (rr < 0 || cc < 0 || rr >= dist_.rows || cc >= dist_.cols) continue;
    const cv::Point2d centre(origin_.x + (cc + 0.5) * cell_, origin_.y + (rr + 0.5) * cell_);
    const double d = dist_.at<double>(rr, cc) + cv::norm(centre - p);
    if (d < *dist) *row = rr, *col = cc, *dist = d;
  }
  return std::isfinite(*dist);
}

double GeodesicField::At(cv::Point2d p) const {
  int r = 0, c = 0;
  double d = kUnreachable;
  return StartCell(p, &r, &c, &d) ? d : kUnreachable;
}

std::vector<cv::Point2d> GeodesicField::PathFrom(cv::Point2d p) const {
  std::vector<cv::Point2d> path;
  int r = 0, c = 0;
  double start = kUnreachable;
  if (!StartCell(p, &r, &c, &start)) return path;
  path.push_back(p);
  if (dist_.at<double>(r, c) < start)  // started from a neighbour cell
    path.push_back({origin_.x + (c + 0.5) * cell_, origin_.y + (r + 0.5) * cell_});
  while (dist_.at<double>(r, c) > 0) {
    int best_r = -1, best_c = -1;
    double best = dist_.at<double>(r, c);
    for (int n = 0; n < 8; ++n) {
      const int rr = r + kDr[n], cc = c + kDc[n];
      if (rr < 0 || cc < 0 || rr >= dist_.rows || cc >= dist_.cols) continue;
      if (n >= 4 && (!std::isfinite(dist_.at<double>(r, cc)) || !std::isfinite(dist_.at<double>(rr, c))))
        continue;
      const double d = dist_.at<double>(rr, cc);
      // Follow the Dijkstra predecessor: the neighbour whose distance plus
      // the step equals ours, or at least the smallest one.
      if (d < best) best = d, best_r = rr, best_c = cc;
    }
    if (best_r < 0) break;  // cannot happen on a Dijkstra field
    r = best_r, c = best_c;
    path.push_back({origin_.x + (c + 0.5) * cell_, origin_.y + (r + 0.5) * cell_});
  }
  return path;
}

}  // namespace robohop::simulation
