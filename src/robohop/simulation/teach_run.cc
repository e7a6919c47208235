// The teach run: far-apart waypoints in different rooms, grid paths between
// them (planned with extra clearance), string-pulled, sampled every step_m,
// with the heading looking ahead along the path and turns split into
// in-place rotations of at most kMaxTurn per image.
#include <algorithm>
#include <cmath>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxTurn = 0.3;     // rad between consecutive images
constexpr double kLookahead = 0.6;   // m, the heading looks this far ahead
constexpr double kExtraClearance = 0.15;

bool LineFree(const World& world, cv::Point2d a, cv::Point2d b, double radius) {
  const double length = cv::norm(b - a);
  const int n = std::max(1, static_cast<int>(std::ceil(length / (0.5 * world.options().cell_size))));
  for (int k = 0; k <= n; ++k) {
    const cv::Point2d p = a + (b - a) * (static_cast<double>(k) / n);
    if (!world.IsFree(p.x, p.y, radius)) return false;
  }
  return true;
}

// Greedy string pulling: from each kept point, jump as far along the grid
// path as a straight free line allows.
std::vector<cv::Point2d> StringPull(const World& world, const std::vector<cv::Point2d>& path, double radius) {
  std::vector<cv::Point2d> out;
  if (path.empty()) return out;
  std::size_t i = 0;
  out.push_back(path[0]);
  while (i + 1 < path.size()) {
    std::size_t j = i + 1;
    while (j + 1 < path.size() && LineFree(world, path[i], path[j + 1], radius)) ++j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

struct Candidate {
  cv::Point2d p;
  int room;
};

std::vector<Candidate> Candidates(const World& world, std::mt19937& rng, double clearance) {
  std::vector<Candidate> out;
  const auto& rooms = world.rooms();
  for (int attempt = 0; attempt < 2000 && out.size() < 8 * rooms.size() + 8; ++attempt) {
    const int r = UniformInt(rng, 0, static_cast<int>(rooms.size()) - 1);
    const cv::Rect2d& room = rooms[static_cast<std::size_t>(r)];
    const double mx = std::min(0.25 * room.width, 1.2), my = std::min(0.25 * room.height, 1.2);
    // At a cell centre, so the point's grid cell is free too.
    const double cell = world.options().cell_size;
    const cv::Point2d o = world.Origin();
    const double x = Uniform(rng, room.x + mx, room.x + room.width - mx);
    const double y = Uniform(rng, room.y + my, room.y + room.height - my);
    const cv::Point2d p(o.x + (std::floor((x - o.x) / cell) + 0.5) * cell,
                        o.y + (std::floor((y - o.y) / cell) + 0.5) * cell);
    if (world.IsFree(p.x, p.y, clearance)) out.push_back({p, r});
  }
  return out;
}

double WrapAngle(double a) { return std::remainder(a, 2 * kPi); }

// The nearest point to `p` at a cell centre that is free for `clearance`
// (p itself when free), searched in square rings up to 3 m; p when none.
cv::Point2d NearestFree(const World& world, cv::Point2d p, double clearance) {
  if (world.IsFree(p.x, p.y, clearance)) return p;
  const double cell = world.options().cell_size;
  const int rings = static_cast<int>(std::ceil(3.0 / cell));
  for (int r = 1; r <= rings; ++r) {
    double best = GeodesicField::kUnreachable;
    cv::Point2d found;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (std::max(std::abs(dx), std::abs(dy)) != r) continue;
        const cv::Point2d q(p.x + dx * cell, p.y + dy * cell);
        const double d = std::hypot(dx, dy);
        if (d < best && world.IsFree(q.x, q.y, clearance)) best = d, found = q;
      }
    if (std::isfinite(best)) return found;
  }
  return p;
}

// Grid path from `from` to `to` at `clearance`, string-pulled, ending at
// `to`; empty when there is none.
std::vector<cv::Point2d> Leg(const World& world, const GeodesicField& to_field, cv::Point2d from, cv::Point2d to,
                             double clearance) {
  const std::vector<cv::Point2d> grid = to_field.PathFrom(from);
  if (grid.size() < 2) return {};
  std::vector<cv::Point2d> leg = StringPull(world, grid, clearance);
  leg.back() = to;
  return leg;
}

// The unchanged world's route driven again in a changed one: the same
// waypoints (the nearest free point where an object now stands), each leg
// planned anew; a leg without a path at the route's clearance is tried at
// the robot's radius, then left out.
std::vector<cv::Point2d> Replan(const World& world, const std::vector<cv::Point2d>& waypoints, double clearance,
                                double radius, std::vector<cv::Point2d>* visited) {
  std::vector<cv::Point2d> polyline;
  for (const cv::Point2d& w : waypoints) {
    const cv::Point2d p = NearestFree(world, w, clearance);
    if (polyline.empty()) {
      polyline.push_back(p);
      visited->push_back(p);
      continue;
    }
    std::vector<cv::Point2d> leg;
    for (const double c : {clearance, radius}) {
      leg = Leg(world, GeodesicField::ToPoint(world, p, c), polyline.back(), p, c);
      if (!leg.empty()) break;
    }
    if (leg.empty()) continue;
    polyline.insert(polyline.end(), leg.begin() + 1, leg.end());
    visited->push_back(p);
  }
  return polyline;
}

}  // namespace

bool TeachOptions::IsValid(std::string* error) const {
  if (fields::CheckRanges(*this, error)) return true;
  if (error) *error = "teach " + *error;
  return false;
}

namespace {

// The route through the world: its waypoints (run->waypoints) and the
// polyline driven; `clearance` the one planned with.
std::vector<cv::Point2d> PlanRoute(const World& world, const TeachOptions& options, TeachRun* out_run,
                                   double* out_clearance) {
  TeachRun& run = *out_run;
  std::mt19937 rng(world.options().seed * 747796405u + 2891336453u);
  // Plan with extra clearance when the world allows it.
  double clearance = options.robot_radius + kExtraClearance;
  std::vector<Candidate> candidates = Candidates(world, rng, clearance);
  if (candidates.size() < 2) {
    clearance = options.robot_radius;
    candidates = Candidates(world, rng, clearance);
  }
  Require(candidates.size() >= 2, "teach run: the world has too little free space for the robot");
  *out_clearance = clearance;

  std::vector<bool> visited(world.rooms().size(), false);
  // Start far from a random candidate (an end of the floor plan), then visit
  // the nearest unvisited room each time, at its point farthest from here:
  // consecutive waypoints are far apart and the run rarely backtracks.
  std::size_t current = static_cast<std::size_t>(UniformInt(rng, 0, static_cast<int>(candidates.size()) - 1));
  {
    const GeodesicField field = GeodesicField::ToPoint(world, candidates[current].p, clearance);
    double far = -1;
    std::size_t start = current;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const double d = field.At(candidates[k].p);
      if (std::isfinite(d) && d > far) far = d, start = k;
    }
    current = start;
  }
  run.waypoints.push_back(candidates[current].p);
  visited[static_cast<std::size_t>(candidates[current].room)] = true;
  std::vector<cv::Point2d> polyline{candidates[current].p};
  // The field to the current waypoint; the leg to the next one is planned
  // on the next waypoint's field, which then serves the next pass.
  GeodesicField field = GeodesicField::ToPoint(world, candidates[current].p, clearance);
  for (int w = 1; w < options.waypoints; ++w) {
    if (std::all_of(visited.begin(), visited.end(), [](bool v) { return v; }))
      std::fill(visited.begin(), visited.end(), false);
    // The nearest room to go to (unvisited first, never the current one
    // unless there is only one room), then its farthest candidate.
    const int here = candidates[current].room;
    int room = -1;
    double room_score = GeodesicField::kUnreachable;
    for (const Candidate& c : candidates) {
      const double d = field.At(c.p);
      if (!std::isfinite(d) || (c.room == here && world.rooms().size() > 1)) continue;
      const double score = d + (visited[static_cast<std::size_t>(c.room)] ? 1000 : 0);
      if (score < room_score) room_score = score, room = c.room;
    }
    double best_d = -1;
    std::size_t best = current;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const double d = field.At(candidates[k].p);
      if (candidates[k].room != room || !std::isfinite(d) || d < 1.0) continue;
      if (d > best_d) best_d = d, best = k;
    }
    if (best == current) break;  // nothing reachable from here
    GeodesicField next = GeodesicField::ToPoint(world, candidates[best].p, clearance);
    const std::vector<cv::Point2d> grid = next.PathFrom(candidates[current].p);
    if (grid.size() < 2) break;
    std::vector<cv::Point2d> leg = StringPull(world, grid, clearance);
    leg.back() = candidates[best].p;
    polyline.insert(polyline.end(), leg.begin() + 1, leg.end());
    current = best;
    field = std::move(next);
    visited[static_cast<std::size_t>(candidates[current].room)] = true;
    run.waypoints.push_back(candidates[current].p);
  }
  return polyline;
}

}  // namespace

TeachRun PlanTeachRun(const World& world, const TeachOptions& options) {
  RequireValid(options, "teach options");
  TeachRun run;
  run.options = options;
  double clearance = 0;
  std::vector<cv::Point2d> polyline;
  if (world.options().change > 0) {
    WorldOptions unchanged = world.options();
    unchanged.change = 0;
    TeachRun before;
    PlanRoute(World::Generate(unchanged), options, &before, &clearance);
    polyline = Replan(world, before.waypoints, clearance, options.robot_radius, &run.waypoints);
  } else {
    polyline = PlanRoute(world, options, &run, &clearance);
  }
  Require(polyline.size() >= 2, "teach run: no second waypoint is reachable from the first");

  // Arc length of the polyline vertices, then samples every step_m.
  std::vector<double> s(polyline.size(), 0.0);
  for (std::size_t k = 1; k < polyline.size(); ++k) s[k] = s[k - 1] + cv::norm(polyline[k] - polyline[k - 1]);
  auto at = [&](double q) {
    q = std::clamp(q, 0.0, s.back());
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), q) - s.begin());
    if (k >= s.size()) return polyline.back();
    const double len = s[k] - s[k - 1];
    const double f = len > 0 ? (q - s[k - 1]) / len : 0;
    return polyline[k - 1] + (polyline[k] - polyline[k - 1]) * f;
  };
  std::vector<double> samples;
  for (double q = 0; q < s.back(); q += options.step_m) samples.push_back(q);
  if (s.back() - samples.back() > 1e-6) samples.push_back(s.back());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const cv::Point2d p = at(samples[k]);
    cv::Point2d ahead = at(samples[k] + kLookahead) - p;
    if (cv::norm(ahead) < 1e-6) ahead = p - at(samples[k] - kLookahead);
    const double yaw = std::atan2(ahead.y, ahead.x);
    if (!run.poses.empty()) {  // turn in place first when the heading jumps
      double prev = run.poses.back().yaw;
      while (std::abs(WrapAngle(yaw - prev)) > kMaxTurn) {
        prev = WrapAngle(prev + std::copysign(kMaxTurn, WrapAngle(yaw - prev)));
        run.poses.push_back({run.poses.back().x, run.poses.back().y, prev});
        run.path_m.push_back(run.path_m.back());
      }
    }
    run.poses.push_back({p.x, p.y, WrapAngle(yaw)});
    run.path_m.push_back(samples[k]);
  }
  return run;
}

}  // namespace robohop::simulation
