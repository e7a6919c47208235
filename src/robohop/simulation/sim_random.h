// Internal to the simulator: platform-independent random numbers (hand-written
// distributions over std::mt19937, whose output sequence the standard fixes),
// random looks, and surface patterns shared by the renderer and the top view.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "robohop/simulation/indoor_world.h"

namespace robohop::simulation {

// Uniform in [a, b).
inline double Uniform(std::mt19937& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng()) / 4294967296.0);
}
// Uniform integer in [lo, hi].
inline int UniformInt(std::mt19937& rng, int lo, int hi) {
  return lo + static_cast<int>(rng() % static_cast<std::uint32_t>(hi - lo + 1));
}

// BGR of hue (degrees), saturation and value in [0, 1].
cv::Vec3b HsvToBgr(double hue, double saturation, double value);
World::Look RandomObjectLook(std::mt19937& rng);
World::Look RandomWallLook(std::mt19937& rng);

// Distance (m) from (x, y) to an object's footprint (0 inside).
double ObjectDistance(const SimObject& object, double x, double y);

// Integer lattice hash in [0, 1).
inline double Hash01(int a, int b, int seed) {
  std::uint32_t h = static_cast<std::uint32_t>(a) * 73856093u ^
                    static_cast<std::uint32_t>(b) * 19349663u ^
                    static_cast<std::uint32_t>(seed) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<double>(h & 0xffffffu) / 16777216.0;
}

// Weight of colour2 in [0, 1] at surface coordinates (u, v) in metres.
inline double PatternMix(const World::Look& look, double u, double v, int salt) {
  const double s = 1.0 / look.scale;
  const double a = u * s, b = v * s;
  switch (look.pattern) {
    case 1: return (static_cast<int>(std::floor(b)) & 1) ? 1.0 : 0.0;
    case 2: return (static_cast<int>(std::floor(a)) & 1) ? 1.0 : 0.0;
    case 3: return ((static_cast<int>(std::floor(a)) + static_cast<int>(std::floor(b))) & 1) ? 1.0 : 0.0;
    case 4: {
      const double fa = a - std::floor(a) - 0.5, fb = b - std::floor(b) - 0.5;
      return fa * fa + fb * fb < 0.09 ? 1.0 : 0.0;
    }
    case 5: return a - std::floor(a);
    case 6: return Hash01(static_cast<int>(std::floor(a)), static_cast<int>(std::floor(b)), salt);
    case 7: return (static_cast<int>(std::floor((a + b) * 0.7071)) & 1) ? 1.0 : 0.0;
    case 8: {  // tiles: grout lines and a per-tile shade
      const double fa = a - std::floor(a), fb = b - std::floor(b);
      if (fa < 0.04 || fb < 0.04) return 1.0;
      return 0.25 * Hash01(static_cast<int>(std::floor(a)), static_cast<int>(std::floor(b)), salt);
    }
    default: return 0.15 * Hash01(static_cast<int>(std::floor(a * 2)), static_cast<int>(std::floor(b * 2)), salt);
  }
}

}  // namespace robohop::simulation
