// Renderer: 2.5D ray casting. One ray per image column finds the nearest
// wall (walls are full height, so nothing beyond it is visible) and every
// object footprint it enters before that wall; the column is painted
// ceiling / wall / floor, then objects far to near (footprints never
// overlap, so painter's order is exact). Floor and ceiling use per-row
// depths (floor casting); depth is the distance along the optical axis,
// which is the ray parameter because the ray direction is
// forward + x_cam * right.
#include <algorithm>
#include <cmath>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {
namespace {

constexpr double kNear = 1e-3;
constexpr double kPi = 3.14159265358979323846;

struct ObjectHit {
  double t_in, t_out;
  double u;      // surface coordinate along the entered face (m)
  double shade;  // face orientation factor
  const SimObject* object;
};

struct Painter {
  cv::Vec3b* bgr;
  int* ids;
  float* depth;
  int width, height, column;
  double cy, focal, cam_h;

  void Pixel(int row, int id, double t, const cv::Vec3b& colour) const {
    const int k = row * width + column;
    bgr[k] = colour;
    ids[k] = id;
    depth[k] = static_cast<float>(t);
  }
  // First row whose centre lies at or below image height y (clamped).
  int Row(double y) const {
    return std::clamp(static_cast<int>(std::ceil(y - 0.5)), 0, height);
  }
  // Image y of a point at height z and depth t.
  double ImageY(double z, double t) const { return cy - focal * (z - cam_h) / t; }
};

cv::Vec3b Shade(const World::Look& look, double u, double v, int salt, double shade) {
  const double m = PatternMix(look, u, v, salt);
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    const double value = (look.colour[c] * (1 - m) + look.colour2[c] * m) * shade;
    out[c] = static_cast<std::uint8_t>(std::min(255.0, value));
  }
  return out;
}

double Falloff(double t) { return 1.0 / (1.0 + 0.04 * t); }

}  // namespace

bool CameraOptions::IsValid(std::string* error) const {
  // The declared ranges (height_m below the walls' top, World::kWallHeight).
  if (fields::CheckRanges(*this, error)) return true;
  if (error) *error = "camera " + *error;
  return false;
}

Renderer::Renderer(const World& world, const CameraOptions& camera) : world_(world), camera_(camera) {
  RequireValid(camera, "camera options");
  focal_ = (camera.width / 2.0) / std::tan(camera.hfov_deg * kPi / 360.0);
  frame_.bgr.create(camera.height, camera.width, CV_8UC3);
  frame_.instance_ids.create(camera.height, camera.width, CV_32S);
  frame_.depth.create(camera.height, camera.width, CV_32F);
  const double cy = camera.height / 2.0;
  row_floor_depth_.assign(static_cast<std::size_t>(camera.height), 1e4);
  row_ceiling_depth_.assign(static_cast<std::size_t>(camera.height), 1e4);
  for (int i = 0; i < camera.height; ++i) {
    const double dy = i + 0.5 - cy;
    if (dy > 1e-9) row_floor_depth_[static_cast<std::size_t>(i)] = camera.height_m * focal_ / dy;
    if (dy < -1e-9)
      row_ceiling_depth_[static_cast<std::size_t>(i)] = (World::kWallHeight - camera.height_m) * focal_ / -dy;
  }
}

const RenderedFrame& Renderer::Render(const Pose2D& pose) {
  const int W = camera_.width, H = camera_.height;
  const double cx = W / 2.0, h = camera_.height_m;
  const double fx = std::cos(pose.yaw), fy = std::sin(pose.yaw);  // forward
  const double rx = fy, ry = -fx;                                 // right
  const double px = pose.x, py = pose.y;
  Painter paint{frame_.bgr.ptr<cv::Vec3b>(), frame_.instance_ids.ptr<int>(), frame_.depth.ptr<float>(),
                W, H, 0, H / 2.0, focal_, h};
  const World::Look& floor_look = world_.LookOf(1);
  const World::Look& ceiling_look = world_.LookOf(2);
  std::vector<ObjectHit> hits;
  hits.reserve(world_.objects().size());

  for (int c = 0; c < W; ++c) {
    paint.column = c;
    const double xc = (c + 0.5 - cx) / focal_;
    const double dx = fx + xc * rx, dy = fy + xc * ry;
    const double inv_len = 1.0 / std::sqrt(dx * dx + dy * dy);

    // Nearest wall.
    double t_wall = 1e4, wall_u = 0, wall_shade = 1;
    int wall_id = 0;
    for (const World::Wall& w : world_.walls()) {
      if (w.a.x == w.b.x) {
        if (std::abs(dx) < 1e-12) continue;
        const double t = (w.a.x - px) / dx;
        if (t <= kNear || t >= t_wall) continue;
        const double y = py + t * dy;
        if (y < std::min(w.a.y, w.b.y) || y > std::max(w.a.y, w.b.y)) continue;
        t_wall = t, wall_u = y, wall_id = w.instance_id, wall_shade = std::abs(dx) * inv_len;
      } else {
        if (std::abs(dy) < 1e-12) continue;
        const double t = (w.a.y - py) / dy;
        if (t <= kNear || t >= t_wall) continue;
        const double x = px + t * dx;
        if (x < std::min(w.a.x, w.b.x) || x > std::max(w.a.x, w.b.x)) continue;
        t_wall = t, wall_u = x, wall_id = w.instance_id, wall_shade = std::abs(dy) * inv_len;
      }
    }

    // Ceiling, wall, floor.
    const int wall_top = wall_id ? paint.Row(paint.ImageY(World::kWallHeight, t_wall)) : 0;
    const int wall_bottom = wall_id ? paint.Row(paint.ImageY(0, t_wall)) : 0;
    for (int i = 0; i < H; ++i) {
      if (wall_id && i >= wall_top && i < wall_bottom) {
        const double z = h + (H / 2.0 - i - 0.5) * t_wall / focal_;
        const World::Look& look = world_.LookOf(wall_id);
        paint.Pixel(i, wall_id, t_wall,
                    Shade(look, wall_u, z, wall_id, (0.6 + 0.4 * wall_shade) * Falloff(t_wall)));
        continue;
      }
      const bool floor = i + 0.5 > H / 2.0;
      const double t = floor ? row_floor_depth_[static_cast<std::size_t>(i)]
                             : row_ceiling_depth_[static_cast<std::size_t>(i)];
      const double wx = px + t * dx, wy = py + t * dy;
      paint.Pixel(i, floor ? 1 : 2, t,
                  Shade(floor ? floor_look : ceiling_look, wx, wy, floor ? 1 : 2, Falloff(t)));
    }

    // Objects entered before the wall, far to near.
    hits.clear();
    for (const SimObject& o : world_.objects()) {
      ObjectHit hit{0, 0, 0, 1, &o};
      if (o.cylinder) {
        const double ox = px - o.center.x, oy = py - o.center.y, r = o.half_extent.x;
        const double a = dx * dx + dy * dy, b = 2 * (dx * ox + dy * oy), q = ox * ox + oy * oy - r * r;
        const double disc = b * b - 4 * a * q;
        if (disc <= 0) continue;
        const double s = std::sqrt(disc);
        hit.t_in = (-b - s) / (2 * a);
        hit.t_out = (-b + s) / (2 * a);
        if (hit.t_in <= kNear || hit.t_in >= t_wall) continue;
        const double hx = ox + hit.t_in * dx, hy = oy + hit.t_in * dy;
        hit.u = std::atan2(hy, hx) * r;
        hit.shade = std::abs(hx * dx + hy * dy) * inv_len / r;
      } else {
        const double x0 = o.center.x - o.half_extent.x, x1 = o.center.x + o.half_extent.x;
        const double y0 = o.center.y - o.half_extent.y, y1 = o.center.y + o.half_extent.y;
        double tx0 = -1e300, tx1 = 1e300, ty0 = -1e300, ty1 = 1e300;
        if (std::abs(dx) > 1e-12) {
          tx0 = (x0 - px) / dx, tx1 = (x1 - px) / dx;
          if (tx0 > tx1) std::swap(tx0, tx1);
        } else if (px < x0 || px > x1) {
          continue;
        }
        if (std::abs(dy) > 1e-12) {
          ty0 = (y0 - py) / dy, ty1 = (y1 - py) / dy;
          if (ty0 > ty1) std::swap(ty0, ty1);
        } else if (py < y0 || py > y1) {
          continue;
        }
        hit.t_in = std::max(tx0, ty0);
        hit.t_out = std::min(tx1, ty1);
        if (hit.t_out <= hit.t_in || hit.t_in <= kNear || hit.t_in >= t_wall) continue;
        const bool x_face = tx0 > ty0;
        hit.u = x_face ? py + hit.t_in * dy : px + hit.t_in * dx;
        hit.shade = (x_face ? std::abs(dx) : std::abs(dy)) * inv_len;
      }
      hits.push_back(hit);
    }
    std::sort(hits.begin(), hits.end(), [](const ObjectHit& a, const ObjectHit& b) { return a.t_in > b.t_in; });
    for (const ObjectHit& hit : hits) {
      const SimObject& o = *hit.object;
      const World::Look& look = world_.LookOf(o.instance_id);
      const int id = o.instance_id;
      if (o.top < h) {  // top face, seen from above
        const int r0 = paint.Row(paint.ImageY(o.top, hit.t_out));
        const int r1 = paint.Row(paint.ImageY(o.top, hit.t_in));
        for (int i = r0; i < r1; ++i) {
          const double t = focal_ * (h - o.top) / (i + 0.5 - H / 2.0);
          paint.Pixel(i, id, t, Shade(look, px + t * dx, py + t * dy, id, 0.95 * Falloff(t)));
        }
      }
      if (o.bottom > h) {  // bottom face, seen from below
        const int r0 = paint.Row(paint.ImageY(o.bottom, hit.t_in));
        const int r1 = paint.Row(paint.ImageY(o.bottom, hit.t_out));
        for (int i = r0; i < r1; ++i) {
          const double t = focal_ * (o.bottom - h) / (H / 2.0 - i - 0.5);
          paint.Pixel(i, id, t, Shade(look, px + t * dx, py + t * dy, id, 0.5 * Falloff(t)));
        }
      }
      const int r0 = paint.Row(paint.ImageY(o.top, hit.t_in));
      const int r1 = paint.Row(paint.ImageY(o.bottom, hit.t_in));
      const double shade = (0.55 + 0.45 * hit.shade) * Falloff(hit.t_in);
      for (int i = r0; i < r1; ++i) {
        const double z = h + (H / 2.0 - i - 0.5) * hit.t_in / focal_;
        paint.Pixel(i, id, hit.t_in, Shade(look, hit.u, z, id, shade));
      }
    }
  }
  return frame_;
}

}  // namespace robohop::simulation
