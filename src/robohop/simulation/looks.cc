// Seeded looks: distinct colours and patterns for objects, mild tints for walls.
#include <algorithm>
#include <cmath>

#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {

cv::Vec3b HsvToBgr(double hue, double saturation, double value) {
  hue = std::fmod(std::fmod(hue, 360.0) + 360.0, 360.0);
  const double c = value * saturation;
  const double x = c * (1 - std::abs(std::fmod(hue / 60.0, 2.0) - 1));
  const double m = value - c;
  double r = 0, g = 0, b = 0;
  if (hue < 60) { r = c; g = x; }
  else if (hue < 120) { r = x; g = c; }
  else if (hue < 180) { g = c; b = x; }
  else if (hue < 240) { g = x; b = c; }
  else if (hue < 300) { r = x; b = c; }
  else { r = c; b = x; }
  auto to8 = [&](double v) { return static_cast<std::uint8_t>(std::clamp((v + m) * 255.0 + 0.5, 0.0, 255.0)); };
  return cv::Vec3b(to8(b), to8(g), to8(r));
}

World::Look RandomObjectLook(std::mt19937& rng) {
  World::Look look;
  const double hue = Uniform(rng, 0, 360);
  look.colour = HsvToBgr(hue, Uniform(rng, 0.45, 0.95), Uniform(rng, 0.5, 0.95));
  // The second colour: a contrasting hue or a darker/lighter shade.
  if (Uniform(rng, 0, 1) < 0.5) {
    look.colour2 = HsvToBgr(hue + Uniform(rng, 90, 270), Uniform(rng, 0.3, 0.9), Uniform(rng, 0.3, 0.9));
  } else {
    look.colour2 = HsvToBgr(hue, Uniform(rng, 0.2, 0.6), Uniform(rng, 0.15, 0.4));
  }
  look.pattern = UniformInt(rng, 0, 7);
  look.scale = Uniform(rng, 0.06, 0.3);
  return look;
}

World::Look RandomWallLook(std::mt19937& rng) {
  World::Look look;
  const double hue = Uniform(rng, 0, 360);
  const double saturation = Uniform(rng, 0.08, 0.3), value = Uniform(rng, 0.72, 0.9);
  look.colour = HsvToBgr(hue, saturation, value);
  look.colour2 = HsvToBgr(hue, saturation + 0.05, value - Uniform(rng, 0.06, 0.12));
  const int patterns[] = {0, 2, 6, 1};
  look.pattern = patterns[UniformInt(rng, 0, 3)];
  look.scale = look.pattern == 6 ? Uniform(rng, 0.3, 0.6) : Uniform(rng, 0.15, 0.4);
  return look;
}

}  // namespace robohop::simulation
