#include "robohop/simulation/demo_scene.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace robohop::simulation::demo {
namespace {

constexpr double kPi = 3.14159265358979323846;

// std::mt19937 is specified bit-exactly by the standard; the distributions
// are not, so they are written here.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  double Unit() { return static_cast<double>(gen_()) * (1.0 / 4294967296.0); }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  int Int(int lo, int hi_inclusive) {
    const int n = hi_inclusive - lo + 1;
    return lo + std::min(n - 1, static_cast<int>(Unit() * n));
  }
  std::uint32_t Bits() { return static_cast<std::uint32_t>(gen_()); }

 private:
  std::mt19937 gen_;
};

// HSV (hue in degrees, s and v in [0, 1]) to BGR 0..255.
std::array<float, 3> HsvToBgr(double h, double s, double v) {
  h = std::fmod(std::fmod(h, 360.0) + 360.0, 360.0) / 60.0;
  const int i = static_cast<int>(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (i) {
    case 0: r = v; g = t; b = p; break;
    case 1: r = q; g = v; b = p; break;
    case 2: r = p; g = v; b = t; break;
    case 3: r = p; g = q; b = v; break;
    case 4: r = t; g = p; b = v; break;
    default: r = v; g = p; b = q; break;
  }
  return {static_cast<float>(255 * b), static_cast<float>(255 * g), static_cast<float>(255 * r)};
}

// Footprint radius on the floor (XZ) used to keep floor objects apart.
double FootprintRadius(const Object& o) {
  return 0.5 * std::hypot(o.x1 - o.x0, o.z1 - o.z0) + (o.z0 == o.z1 ? 0.15 : 0.0);
}

// Fills the shape-specific geometry of `o` at footprint centre (x, z).
void PlaceFloorObject(Object& o, double x, double z, Rng& rng) {
  o.cx = x;
  o.cz = z;
  o.y1 = kFloorY;
  switch (o.shape) {
    case Shape::kBox: {
      const double hw = rng.Uniform(0.4, 0.9), hd = rng.Uniform(0.3, 0.6);
      o.x0 = x - hw; o.x1 = x + hw; o.z0 = z - hd; o.z1 = z + hd;
      o.y0 = kFloorY - rng.Uniform(0.5, 1.4);
      break;
    }
    case Shape::kPillar: {
      o.radius = rng.Uniform(0.18, 0.32);
      o.x0 = x - o.radius; o.x1 = x + o.radius; o.z0 = z - o.radius; o.z1 = z + o.radius;
      o.y0 = kFloorY - rng.Uniform(1.8, 3.0);
      break;
    }
    case Shape::kDisc: {
      o.radius = rng.Uniform(0.3, 0.55);
      o.cy = kFloorY - rng.Uniform(0.9, 1.4);
      o.x0 = x - o.radius; o.x1 = x + o.radius; o.z0 = o.z1 = z;
      o.y0 = o.cy - o.radius;
      break;
    }
    case Shape::kBlob: {
      o.pot_top = kFloorY - 0.35;
      o.cy = o.pot_top - rng.Uniform(0.35, 0.55);
      o.blobs.push_back({x, o.pot_top - 0.12, 0.22});
      const int n = rng.Int(6, 8);
      for (int k = 0; k < n; ++k) {
        o.blobs.push_back({x + rng.Uniform(-0.35, 0.35), o.cy + rng.Uniform(-0.3, 0.3),
                           rng.Uniform(0.16, 0.3)});
      }
      o.x0 = x - 0.25; o.x1 = x + 0.25; o.y0 = o.cy;
      for (const Circle& c : o.blobs) {
        o.x0 = std::min(o.x0, c.x - c.r); o.x1 = std::max(o.x1, c.x + c.r);
        o.y0 = std::min(o.y0, c.y - c.r);
      }
      o.z0 = o.z1 = z;
      break;
    }
    case Shape::kPoster: break;  // placed on the wall
  }
}

}  // namespace

Scene MakeScene(const DemoSequenceOptions& options) {
  static constexpr Shape kOrder[] = {Shape::kBox, Shape::kPoster, Shape::kPillar, Shape::kBlob,
                                     Shape::kDisc};
  Rng rng(options.seed);
  Scene scene;
  scene.noise_seed = rng.Bits();
  const double hue0 = rng.Uniform(0, 360);
  const double view_half_width = 0.5 / kFocalPerWidth;  // per metre of depth
  for (int i = 0; i < options.objects; ++i) {
    Object o;
    o.shape = kOrder[i % 5];
    o.texture = static_cast<Texture>((i + i / 5) % 5);
    const double hue = hue0 + 137.50776 * i;  // golden angle: distinct hues
    const double sat = rng.Uniform(0.55, 0.85), val = rng.Uniform(0.72, 0.93);
    o.color_a = HsvToBgr(hue, sat, val);
    o.color_b = HsvToBgr(hue + 20, sat * 0.9, val * 0.45);
    o.angle = rng.Uniform(0, kPi);
    o.noise_seed = rng.Bits();
    switch (o.texture) {
      case Texture::kStripes: o.period = rng.Uniform(0.08, 0.18); break;
      case Texture::kChecker: o.period = rng.Uniform(0.12, 0.25); break;
      case Texture::kDots: o.period = rng.Uniform(0.1, 0.2); break;
      case Texture::kNoise: o.period = rng.Uniform(0.15, 0.35); break;
      case Texture::kGradient: o.period = 1.0; break;
    }
    if (o.shape == Shape::kPoster) {
      const double hw = rng.Uniform(0.4, 0.85), hh = rng.Uniform(0.3, 0.6);
      const double reach = kSidewaysM / 2 + 0.7 * view_half_width * kWallZ;
      for (int attempt = 0; attempt < 200; ++attempt) {
        o.cx = rng.Uniform(-reach, reach);
        o.cy = kFloorY - rng.Uniform(1.3, 2.0);
        bool free = true;
        for (const Object& p : scene.objects) {
          if (p.shape != Shape::kPoster) continue;
          free = free && (o.cx + hw + 0.2 < p.x0 || o.cx - hw - 0.2 > p.x1 ||
                          o.cy + hh + 0.2 < p.y0 || o.cy - hh - 0.2 > p.y1);
        }
        if (free) break;
      }
      o.x0 = o.cx - hw; o.x1 = o.cx + hw; o.y0 = o.cy - hh; o.y1 = o.cy + hh;
      o.cz = o.z0 = o.z1 = kWallZ - 0.01;
    } else {
      Object best;
      for (int attempt = 0; attempt < 200; ++attempt) {
        Object c = o;
        const double z = rng.Uniform(4.2, 8.4);
        const double reach = kSidewaysM / 2 + 0.75 * view_half_width * z;
        PlaceFloorObject(c, rng.Uniform(-reach, reach), z, rng);
        best = c;
        bool free = true;
        for (const Object& p : scene.objects) {
          if (p.shape == Shape::kPoster) continue;
          const double gap = std::hypot(c.cx - p.cx, c.cz - p.cz) - FootprintRadius(c) -
                             FootprintRadius(p);
          free = free && gap >= 0.3;
        }
        if (free) break;
      }
      o = best;
    }
    scene.objects.push_back(std::move(o));
  }
  return scene;
}

Camera MakeCamera(const DemoSequenceOptions& options, int index) {
  const double t = static_cast<double>(index) / (options.frames - 1);
  Camera c;
  c.x = -kSidewaysM / 2 + kSidewaysM * t;
  c.z = kForwardM * t;
  c.width = options.width;
  c.height = options.height;
  c.f = kFocalPerWidth * options.width;
  c.cx = 0.5 * options.width;
  c.cy = 0.4 * options.height;
  return c;
}

double HashUnit(std::int64_t ix, std::int64_t iy, std::uint32_t seed) {
  std::uint32_t h = seed ^ (static_cast<std::uint32_t>(ix) * 0x8da6b343u) ^
                    (static_cast<std::uint32_t>(iy) * 0xd8163841u);
  h = (h ^ (h >> 16)) * 0x7feb352du;
  h = (h ^ (h >> 15)) * 0x846ca68bu;
  h ^= h >> 16;
  return static_cast<double>(h) * (1.0 / 4294967296.0);
}

double ValueNoise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = HashUnit(ix, iy, seed), b = HashUnit(ix + 1, iy, seed);
  const double c = HashUnit(ix, iy + 1, seed), d = HashUnit(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

double Fbm(double x, double y, std::uint32_t seed) {
  return (4 * ValueNoise(x, y, seed) + 2 * ValueNoise(2.03 * x, 2.03 * y, seed + 17) +
          ValueNoise(4.07 * x, 4.07 * y, seed + 31)) / 7.0;
}

}  // namespace robohop::simulation::demo
