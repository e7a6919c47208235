// Internal to the simulation module: the 3D scene behind RenderDemoSequence
// (object layout, camera path) and its ray-cast renderer. World frame: X
// right, Y down, Z forward (metres); the camera looks along +Z from eye
// height kFloorY above the floor.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/simulation/demo_sequence.h"

namespace robohop::simulation::demo {

inline constexpr double kFloorY = 1.3;       // floor plane Y (camera at Y = 0)
inline constexpr double kWallZ = 9.5;        // back wall plane Z
inline constexpr double kSidewaysM = 3.0;    // camera X travel, first to last frame
inline constexpr double kForwardM = 2.5;     // camera Z travel, first to last frame
inline constexpr double kFocalPerWidth = 0.8;  // focal length / image width

enum class Shape { kBox, kPoster, kPillar, kBlob, kDisc };
enum class Texture { kStripes, kChecker, kDots, kNoise, kGradient };

struct Circle {
  double x = 0, y = 0, r = 0;  // in the object's plane (X, Y), metres
};

struct Object {
  Shape shape = Shape::kBox;
  Texture texture = Texture::kStripes;
  // Axis-aligned 3D bounds (metres); planar shapes have z0 == z1.
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0, z1 = 0;
  double cx = 0, cy = 0, cz = 0;  // centre (disc/blob centre, pillar axis)
  double radius = 0;              // pillar, disc
  double pot_top = 0;             // blob: Y of the top of its pot
  std::vector<Circle> blobs;      // plant foliage
  std::array<float, 3> color_a{};  // BGR 0..255, dominant
  std::array<float, 3> color_b{};  // BGR 0..255, pattern / secondary
  double period = 0.2;             // pattern period, metres
  double angle = 0;                // stripe orientation, radians
  std::uint32_t noise_seed = 0;
};

struct Scene {
  std::vector<Object> objects;
  std::uint32_t noise_seed = 0;  // wall and floor texture
};

struct Camera {
  double x = 0, z = 0;  // position (Y = 0)
  double f = 0, cx = 0, cy = 0;  // pinhole intrinsics, pixels
  int width = 0, height = 0;
};

// Lays out options.objects objects from options.seed (deterministic).
Scene MakeScene(const DemoSequenceOptions& options);
// Camera of frame `index` of the sequence.
Camera MakeCamera(const DemoSequenceOptions& options, int index);
// Renders one frame; either output may be null. bgr: CV_8UC3, ids: CV_32S
// (0 background, i + 1 object i).
void RenderFrame(const Scene& scene, const Camera& camera, cv::Mat* bgr, cv::Mat* ids);

// Deterministic helpers (identical on every standard library).
double HashUnit(std::int64_t ix, std::int64_t iy, std::uint32_t seed);  // [0, 1)
double ValueNoise(double x, double y, std::uint32_t seed);            // [0, 1)
double Fbm(double x, double y, std::uint32_t seed);                   // [0, 1), 3 octaves

}  // namespace robohop::simulation::demo
