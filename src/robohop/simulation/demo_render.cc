// Ray-cast renderer of the demo scene: each pixel's ray is tested against the
// wall and floor, then against the objects in painter's order (far to near)
// with a depth test, so occlusion is exact and the instance ids match the
// colours pixel for pixel.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "robohop/simulation/demo_scene.h"

namespace robohop::simulation::demo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Ray {
  double ox, oz;      // origin (Y = 0)
  double dx, dy, dz;  // direction, dz = 1 (t is depth along Z)
};

// A surface point: pattern coordinates, shading and which colour it uses.
struct Hit {
  double t = kInf;
  double u = 0, v = 0;     // pattern coordinates on the surface, metres
  double gradient = 0;     // [0, 1] for the gradient pattern
  double shade = 1;
  bool secondary = false;  // flat color_b (pot, pole, frame, rim)
};

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }
double Smooth(double e0, double e1, double x) {
  const double t = Clamp01((x - e0) / (e1 - e0));
  return t * t * (3 - 2 * t);
}

double VerticalGradient(const Object& o, double y) { return Clamp01((y - o.y0) / (o.y1 - o.y0)); }

bool HitBox(const Object& o, const Ray& r, Hit* h) {
  const double org[3] = {r.ox, 0, r.oz}, dir[3] = {r.dx, r.dy, r.dz};
  const double lo[3] = {o.x0, o.y0, o.z0}, hi[3] = {o.x1, o.y1, o.z1};
  double t_near = -kInf, t_far = kInf;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0) {
      if (org[a] < lo[a] || org[a] > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - org[a]) / dir[a], t1 = (hi[a] - org[a]) / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) { t_near = t0; axis = a; }
    t_far = std::min(t_far, t1);
  }
  if (axis < 0 || t_near > t_far || t_near <= 0) return false;
  const double x = r.ox + t_near * r.dx, y = t_near * r.dy, z = r.oz + t_near * r.dz;
  h->t = t_near;
  if (axis == 0) { h->u = z; h->v = y; h->shade = 0.72; h->gradient = VerticalGradient(o, y); }
  if (axis == 1) { h->u = x; h->v = z; h->shade = 1.15; h->gradient = 0; }
  if (axis == 2) { h->u = x; h->v = y; h->shade = 1.0; h->gradient = VerticalGradient(o, y); }
  return true;
}

bool HitPillar(const Object& o, const Ray& r, Hit* h) {
  const double ox = r.ox - o.cx, oz = r.oz - o.cz;
  const double a = r.dx * r.dx + r.dz * r.dz, b = 2 * (ox * r.dx + oz * r.dz);
  const double c = ox * ox + oz * oz - o.radius * o.radius;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  const double y = t * r.dy;
  if (t > 0 && y >= o.y0 && y <= o.y1) {
    const double nx = (ox + t * r.dx) / o.radius, nz = (oz + t * r.dz) / o.radius;
    // Light from the upper left, behind the camera.
    const double lambert = std::max(0.0, -0.55 * nx - 0.62 * nz);
    h->t = t;
    h->u = std::atan2(nz, nx) * o.radius;
    h->v = y;
    h->shade = 0.42 + 0.75 * lambert;
    h->gradient = VerticalGradient(o, y);
    return true;
  }
  if (y < o.y0 && o.y0 > 0 && r.dy > 0) {  // top cap, seen from above
    const double tc = o.y0 / r.dy;
    const double px = ox + tc * r.dx, pz = oz + tc * r.dz;
    if (px * px + pz * pz > o.radius * o.radius) return false;
    h->t = tc;
    h->u = px;
    h->v = pz;
    h->shade = 1.15;
    return true;
  }
  return false;
}

// Planar shapes facing the camera (disc, poster, blob) at Z = o.cz.
bool HitPlanar(const Object& o, const Ray& r, Hit* h) {
  const double t = o.cz - r.oz;
  if (t <= 0) return false;
  const double x = r.ox + t * r.dx, y = t * r.dy;
  if (x < o.x0 || x > o.x1 || y < o.y0 || y > o.y1) return false;
  h->t = t;
  h->u = x;
  h->v = y;
  h->gradient = VerticalGradient(o, y);
  if (o.shape == Shape::kPoster) {
    const double border = 0.05;
    h->secondary = x < o.x0 + border || x > o.x1 - border || y < o.y0 + border ||
                   y > o.y1 - border;
    h->shade = h->secondary ? 0.8 : 1.0;
    return true;
  }
  if (o.shape == Shape::kDisc) {
    const double rho = std::hypot(x - o.cx, y - o.cy) / o.radius;
    if (rho <= 1) {
      h->secondary = rho > 0.88;
      h->shade = 1.08 - 0.25 * rho * rho;
      h->u = x - o.cx;
      h->v = y - o.cy;
      return true;
    }
    h->secondary = true;  // the pole
    h->shade = 0.8;
    return std::abs(x - o.cx) <= 0.03 && y >= o.cy;
  }
  // Blob: foliage of overlapping circles (sphere-like shading) above a pot.
  double best = 0;
  for (const Circle& c : o.blobs) {
    const double q = 1 - ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y)) / (c.r * c.r);
    best = std::max(best, q);
  }
  if (best > 0) {
    h->shade = 0.55 + 0.55 * std::sqrt(best);
    return true;
  }
  if (y < o.pot_top) return false;
  const double half = 0.2 - 0.06 * (y - o.pot_top) / (kFloorY - o.pot_top);
  h->secondary = true;
  h->shade = 0.85 + 0.3 * (o.cx - x) / half * 0.5;
  return std::abs(x - o.cx) <= half;
}

bool HitObject(const Object& o, const Ray& r, Hit* h) {
  switch (o.shape) {
    case Shape::kBox: return HitBox(o, r, h);
    case Shape::kPillar: return HitPillar(o, r, h);
    default: return HitPlanar(o, r, h);
  }
}

// Pattern mix in [0, 1] between color_a (0) and color_b (1).
double Pattern(const Object& o, const Hit& h) {
  const double p = o.period;
  switch (o.texture) {
    case Texture::kStripes: {
      const double s = h.u * std::cos(o.angle) + h.v * std::sin(o.angle);
      return Smooth(-0.3, 0.3, std::sin(2 * kPi * s / p));
    }
    case Texture::kChecker:
      return ((static_cast<long long>(std::floor(h.u / p)) +
               static_cast<long long>(std::floor(h.v / p))) & 1) ? 0.8 : 0.0;
    case Texture::kDots: {
      const double gu = h.u / p - std::floor(h.u / p) - 0.5, gv = h.v / p - std::floor(h.v / p) - 0.5;
      return 1 - Smooth(0.26, 0.32, std::sqrt(gu * gu + gv * gv));
    }
    case Texture::kNoise: return 0.9 * Smooth(0.38, 0.62, Fbm(h.u / p, h.v / p, o.noise_seed));
    case Texture::kGradient: return 0.85 * h.gradient;
  }
  return 0;
}

std::array<double, 3> Background(const Scene& scene, const Ray& r, double* t_out) {
  const double t_floor = r.dy > 0 ? kFloorY / r.dy : kInf;
  const double t_wall = kWallZ - r.oz;
  if (t_wall <= t_floor) {
    *t_out = t_wall;
    const double x = r.ox + t_wall * r.dx, y = t_wall * r.dy;
    if (y > kFloorY - 0.12) return {150, 156, 162};  // skirting board
    const double m = (0.93 + 0.09 * Fbm(1.5 * x, 1.5 * y, scene.noise_seed)) *
                     (1 - 0.08 * Clamp01(-y / 3.0));
    return {198 * m, 206 * m, 214 * m};
  }
  *t_out = t_floor;
  const double x = r.ox + t_floor * r.dx, z = r.oz + t_floor;
  const bool odd = (static_cast<long long>(std::floor(x / 0.8)) +
                    static_cast<long long>(std::floor(z / 0.8))) & 1;
  double m = (odd ? 1.06 : 0.98) * (0.93 + 0.1 * Fbm(2 * x, 2 * z, scene.noise_seed + 7));
  for (const Object& o : scene.objects) {  // soft contact shadows
    if (o.shape == Shape::kPoster) continue;
    double d;
    if (o.shape == Shape::kBox) {
      d = std::hypot(std::max({o.x0 - x, 0.0, x - o.x1}), std::max({o.z0 - z, 0.0, z - o.z1}));
    } else {
      const double base = o.shape == Shape::kPillar ? o.radius : o.shape == Shape::kBlob ? 0.2 : 0.05;
      d = std::max(0.0, std::hypot(x - o.cx, z - o.cz) - base);
    }
    m *= 1 - 0.35 * std::exp(-(d * d) / 0.06);
  }
  return {116 * m, 130 * m, 148 * m};
}

// Pixel bounds of an object's 3D box (clamped to the image).
cv::Rect ProjectedBounds(const Object& o, const Camera& c) {
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
  for (double x : {o.x0, o.x1}) for (double y : {o.y0, o.y1}) for (double z : {o.z0, o.z1}) {
    const double depth = z - c.z;
    if (depth <= 0.05) return {0, 0, c.width, c.height};
    const double u = c.cx + c.f * (x - c.x) / depth, v = c.cy + c.f * y / depth;
    u0 = std::min(u0, u); u1 = std::max(u1, u); v0 = std::min(v0, v); v1 = std::max(v1, v);
  }
  const double lo_x = std::max(0.0, std::floor(u0) - 1), hi_x = std::min<double>(c.width, std::ceil(u1) + 1);
  const double lo_y = std::max(0.0, std::floor(v0) - 1), hi_y = std::min<double>(c.height, std::ceil(v1) + 1);
  if (hi_x <= lo_x || hi_y <= lo_y) return {};
  return {static_cast<int>(lo_x), static_cast<int>(lo_y), static_cast<int>(hi_x - lo_x),
          static_cast<int>(hi_y - lo_y)};
}

std::uint8_t ToByte(double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0))); }

}  // namespace

void RenderFrame(const Scene& scene, const Camera& camera, cv::Mat* bgr, cv::Mat* ids) {
  const int w = camera.width, h = camera.height;
  cv::Mat depth(h, w, CV_64F);
  if (bgr) bgr->create(h, w, CV_8UC3);
  if (ids) ids->create(h, w, CV_32S);
  auto ray_at = [&](int x, int y) {
    return Ray{camera.x, camera.z, (x + 0.5 - camera.cx) / camera.f, (y + 0.5 - camera.cy) / camera.f, 1.0};
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double t;
      const auto c = Background(scene, ray_at(x, y), &t);
      depth.at<double>(y, x) = t;
      if (bgr) bgr->at<cv::Vec3b>(y, x) = {ToByte(c[0]), ToByte(c[1]), ToByte(c[2])};
      if (ids) ids->at<std::int32_t>(y, x) = 0;
    }
  }
  // Painter's order, far to near; the depth test settles ties and overlaps.
  std::vector<std::size_t> order(scene.objects.size());
  std::iota(order.begin(), order.end(), 0);
  auto dist = [&](const Object& o) { return std::hypot(o.cx - camera.x, o.cz - camera.z); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return dist(scene.objects[a]) > dist(scene.objects[b]);
  });
  for (std::size_t i : order) {
    const Object& o = scene.objects[i];
    const cv::Rect box = ProjectedBounds(o, camera);
    for (int y = box.y; y < box.y + box.height; ++y) {
      for (int x = box.x; x < box.x + box.width; ++x) {
        Hit hit;
        if (!HitObject(o, ray_at(x, y), &hit) || hit.t >= depth.at<double>(y, x)) continue;
        depth.at<double>(y, x) = hit.t;
        if (ids) ids->at<std::int32_t>(y, x) = static_cast<std::int32_t>(i + 1);
        if (!bgr) continue;
        const double m = hit.secondary ? 1.0 : Pattern(o, hit);
        cv::Vec3b& px = bgr->at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) px[k] = ToByte((o.color_a[k] + (o.color_b[k] - o.color_a[k]) * m) * hit.shade);
      }
    }
  }
}

}  // namespace robohop::simulation::demo
