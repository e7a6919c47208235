// The navigation simulator: seeded, procedurally generated indoor
// worlds (rooms, corridors, doors; walls, floor and ceiling as "stuff";
// 20-60 textured objects of 10+ categories, some repeated), a CPU renderer
// (2.5D ray casting: RGB, instance ids, depth), a unicycle robot with
// collisions, and geodesic distances on an occupancy grid.
// Same seed, same world, same images, on every platform (std::mt19937 with
// hand-written distributions). World frame: metres, x right, y up (top
// view), yaw counter-clockwise from +x.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"
#include "robohop/core/progress.h"

namespace robohop::simulation {

// The options of each struct below are declared once, in its Describe
// (core/fields.h): the CLI's flags, Python's keywords and the ROS sim
// node's parameters derive from it, and IsValid checks the declared ranges
// (fields::CheckRanges) beside the struct's cross-field rules.
struct WorldOptions {
  std::uint32_t seed = 1;
  int rooms = 4;            // rooms joined by doors / corridors, [1, 16]
  int min_objects = 20;     // objects placed in total, [1, 200]
  int max_objects = 60;     // [min_objects, 200]
  double cell_size = 0.05;  // occupancy grid resolution in metres, [0.01, 0.5]
  // The same world after a change (limitation (b) of the paper): this
  // fraction of its objects, round(change x objects) of them chosen by
  // change_seed, each moved elsewhere, removed, or replaced by another
  // object in its place (World::changes() lists them). 0: the world itself,
  // unchanged. [0, 1].
  double change = 0;
  std::uint32_t change_seed = 1;

  template <class V>
  void Describe(V& v) {
    v(seed, {.name = "seed", .doc = "world seed (same seed, same world, same images)"});
    v(rooms, {.name = "rooms", .range = fields::In(1, 16), .unit = "rooms",
              .doc = "rooms joined by doors / corridors"});
    v(min_objects, {.name = "min_objects", .range = fields::In(1, 200), .unit = "objects",
                    .doc = "fewest objects placed in total"});
    v(max_objects, {.name = "max_objects", .range = fields::In(1, 200), .unit = "objects",
                    .doc = "most objects placed in total (>= min_objects)"});
    v(cell_size, {.name = "cell_size", .range = fields::In(0.01, 0.5), .unit = "m",
                  .doc = "occupancy grid resolution"});
    v(change, {.name = "change", .range = fields::In(0, 1), .unit = "of the objects",
               .doc = "the same world after this fraction of its objects was moved, removed or replaced (0: "
                      "unchanged)"});
    v(change_seed, {.name = "change_seed", .doc = "which objects change, and how (with change > 0)"});
  }
  // Also: max_objects >= min_objects.
  bool IsValid(std::string* error) const;
};

struct Pose2D {
  double x = 0, y = 0;  // metres
  double yaw = 0;       // radians, counter-clockwise from +x
};

// Instance ids: 0 = nothing (never rendered), 1 = floor, 2 = ceiling,
// 3.. = walls (one id per room wall side), then objects. Every id > 0 has a
// category; "floor", "ceiling" and "wall" are stuff.
struct SimObject {
  int instance_id = 0;
  std::string category;      // e.g. "sofa", "painting", "plant"
  cv::Point2d center;        // footprint centre (m)
  cv::Point2d half_extent;   // axis-aligned box footprint half sizes (m)
  bool cylinder = false;     // footprint is a circle of radius half_extent.x
  double bottom = 0, top = 1;  // vertical extent above the floor (m)
  bool blocks_motion = true;   // paintings on walls do not
};

// One object a changed world (WorldOptions::change) changed. Ids are the
// instance ids: a kept or moved object keeps its id in the changed world, a
// removed one's is gone, a replacement gets a new one.
struct ObjectChange {
  enum class Kind { kMoved, kRemoved, kReplaced };
  Kind kind = Kind::kMoved;
  int instance_id = 0;      // the object of the unchanged world
  int new_instance_id = 0;  // kReplaced: the object standing in its place now (else 0)
};
const char* ObjectChangeName(ObjectChange::Kind kind);  // "moved", "removed", "replaced"

class World {
 public:
  static constexpr double kWallHeight = 2.6;  // walls and ceiling (m)

  // Appearance of an instance (base colour BGR, a second colour, and a
  // pattern id/scale), so the renderer and tests agree.
  struct Look {
    cv::Vec3b colour;
    int pattern = 0;     // 0 plain, 1 h-stripes, 2 v-stripes, 3 checks, 4 dots,
                         // 5 gradient, 6 noise, 7 diagonal stripes, 8 tiles
    double scale = 0.25; // pattern period (m)
    cv::Vec3b colour2;   // the pattern's second colour
  };

  // A world built from explicit parts (tests, hand-made scenes). Free space
  // is the union of `rooms` and `passages` (axis-aligned rectangles, x right,
  // y up; cv::Rect2d spans [x, x+width] x [y, y+height]); walls are derived
  // as the boundary of that union, one instance id per room or passage side
  // (a door's jambs, a corridor's walls). Objects
  // get instance ids after the walls, in order (their instance_id is
  // overwritten); `object_looks` (empty or one per object) overrides the
  // seeded looks. Throws robohop::Error on an empty or invalid layout.
  struct Layout {
    std::vector<cv::Rect2d> rooms;
    std::vector<cv::Rect2d> passages;  // doors/corridors; their walls take the
                                       // look of the first room they touch
    std::vector<SimObject> objects;
    std::vector<Look> object_looks;
    // Empty (ids in order after the walls), or one instance id per object,
    // increasing, above the walls' (a changed world keeps its objects' ids).
    std::vector<int> object_ids;
    std::uint32_t seed = 1;            // for the looks
    double cell_size = 0.05;
  };
  static World FromLayout(const Layout& layout);

  // Throws robohop::Error on invalid options. With options.change > 0: the
  // world of the same options without the change, then the change applied
  // (changes()); its objects keep their instance ids.
  static World Generate(const WorldOptions& options);
  // What options.change changed, in the order chosen (empty when unchanged).
  const std::vector<ObjectChange>& changes() const { return changes_; }

  const WorldOptions& options() const { return options_; }
  const std::vector<SimObject>& objects() const { return objects_; }
  // Category of any instance id > 0 (walls, floor, ceiling, objects);
  // throws robohop::Error for an unknown id.
  const std::string& CategoryOf(int instance_id) const;
  // All ids > 0 with their categories (what categories.json holds).
  std::vector<std::pair<int, std::string>> Categories() const;
  static bool IsStuff(const std::string& category);

  // True when a disc of `radius` at (x, y) touches no wall and no
  // motion-blocking object.
  bool IsFree(double x, double y, double radius) const;
  // Occupancy grid (CV_8U, 255 = blocked) inflated by `radius`; row 0 is the
  // lowest y. Cell (r, c) covers [c, c+1) x [r, r+1) * cell_size from Origin().
  cv::Mat Occupancy(double radius) const;
  cv::Point2d Origin() const;
  cv::Size2d Extent() const;  // metres

  // Internal representation used by the renderer and the grid code.
  struct Wall {
    cv::Point2d a, b;  // segment (m), axis aligned
    int instance_id;
  };
  const std::vector<Wall>& walls() const { return walls_; }
  const Look& LookOf(int instance_id) const;

  // Room interiors and passages (free space is their union).
  const std::vector<cv::Rect2d>& rooms() const { return rooms_; }
  const std::vector<cv::Rect2d>& passages() const { return passages_; }
  // Index of the room containing p, or -1 (in a passage, a wall or outside).
  int RoomOf(cv::Point2d p) const;
  // The object with this instance id, or nullptr.
  const SimObject* FindObject(int instance_id) const;

 private:
  bool InFreeArea(double x, double y) const;

  WorldOptions options_;
  std::vector<SimObject> objects_;
  std::vector<Wall> walls_;
  std::vector<std::pair<int, std::string>> categories_;  // sorted by id
  std::vector<Look> looks_;  // indexed by instance id
  std::vector<ObjectChange> changes_;
  std::vector<cv::Rect2d> rooms_, passages_;
  cv::Point2d origin_;
  cv::Size2d extent_;
  friend class WorldBuilder;
};

struct CameraOptions {
  int width = 320, height = 240;  // [16, 4096]
  double hfov_deg = 120;          // pinhole, (1, 170)
  double height_m = 1.0;          // camera height above the floor, (0, wall height)

  template <class V>
  void Describe(V& v) {
    v(width, {.name = "width", .range = fields::In(16, 4096), .unit = "px", .doc = "image width"});
    v(height, {.name = "height", .range = fields::In(16, 4096), .unit = "px", .doc = "image height"});
    v(hfov_deg, {.name = "hfov_deg", .range = {1, 170, true, true}, .unit = "deg",
                 .doc = "horizontal field of view (pinhole)", .alias = "hfov"});
    v(height_m, {.name = "height_m", .range = {0, World::kWallHeight, true, true}, .unit = "m",
                 .doc = "camera height above the floor (below the walls' top)", .alias = "camera_height_m"});
  }
  // Messages name "camera <field>".
  bool IsValid(std::string* error) const;
};

struct RenderedFrame {
  cv::Mat bgr;           // CV_8UC3
  cv::Mat instance_ids;  // CV_32S, the id seen at each pixel
  cv::Mat depth;         // CV_32F, metres along the optical axis
};

// Renders what the camera at `pose` sees. Reuse one Renderer per thread to
// keep its buffers. Exact occlusion, distance shading, textured surfaces.
class Renderer {
 public:
  Renderer(const World& world, const CameraOptions& camera);
  const RenderedFrame& Render(const Pose2D& pose);
  const CameraOptions& camera() const { return camera_; }
  // Pinhole intrinsics: fx = fy = (width / 2) / tan(hfov / 2), principal
  // point at the image centre (width / 2, height / 2).
  double focal() const { return focal_; }

 private:
  const World& world_;
  CameraOptions camera_;
  RenderedFrame frame_;
  double focal_ = 1;
  std::vector<double> row_floor_depth_, row_ceiling_depth_;  // per image row
};

struct RobotOptions {
  double radius = 0.2;       // collision disc (m), (0, 1]
  double dt = 0.2;           // seconds per step, (0, 10]
  double max_v = 0.5;        // |v| clamp (m/s)
  double max_omega = 1.5;    // |omega| clamp (rad/s)

  template <class V>
  void Describe(V& v) {
    v(radius, {.name = "radius", .range = fields::OpenClosed(0, 1), .unit = "m",
               .doc = "the robot's collision disc radius", .alias = "robot_radius"});
    v(dt, {.name = "dt", .range = fields::OpenClosed(0, 10), .unit = "s", .doc = "seconds per step"});
    v(max_v, {.name = "max_v", .range = fields::AtLeast(0), .unit = "m/s", .doc = "|v| clamp"});
    v(max_omega, {.name = "max_omega", .range = fields::AtLeast(0), .unit = "rad/s", .doc = "|omega| clamp"});
  }
  // Messages name "robot <field>".
  bool IsValid(std::string* error) const;
};

struct StepResult {
  Pose2D pose;
  bool collided = false;  // the translation was blocked (rotation still applied)
};

// One unicycle step of dt with (v, omega) clamped; a translation that would
// put the robot's disc into a wall or object is cut short at contact (or not
// taken) and reported as a collision. The motion is integrated as exact arcs
// in substeps of at most half a grid cell (no tunnelling at any speed); a
// robot whose start pose is not free does not translate. Throws
// robohop::Error on invalid robot options or non-finite v / omega.
StepResult StepUnicycle(const World& world, const Pose2D& pose, double v, double omega,
                        const RobotOptions& robot);

// Geodesic distances (m) on the occupancy grid inflated by the robot radius,
// 8-connected with diagonal cost sqrt(2) * cell (Dijkstra from a goal set).
class GeodesicField {
 public:
  static constexpr double kUnreachable = std::numeric_limits<double>::infinity();
  // Distance to the point (x, y) (seeded at its cell, or at that cell's free
  // 8-neighbours when the cell itself is blocked).
  static GeodesicField ToPoint(const World& world, cv::Point2d goal, double robot_radius);
  // Distance to an object: 0 on free cells touching its (inflated)
  // footprint, so "within 1 m of the goal object" is At(p) <= 1.
  static GeodesicField ToObject(const World& world, int instance_id, double robot_radius);
  // kUnreachable outside / blocked / cut off. A point whose own cell is
  // blocked (e.g. a free robot pose less than half a cell inside the
  // inflation) takes its best reachable 8-neighbour's distance plus the
  // offset to that cell's centre.
  double At(cv::Point2d p) const;
  // Grid path from p down the distance field to the goal (m, world frame):
  // p itself, then cell centres one grid step apart; empty when At(p) is
  // kUnreachable.
  std::vector<cv::Point2d> PathFrom(cv::Point2d p) const;

 private:
  // The cell At/PathFrom start from and its distance; false when none.
  bool StartCell(cv::Point2d p, int* row, int* col, double* dist) const;
  cv::Mat dist_;  // CV_64F
  cv::Point2d origin_;
  double cell_ = 0.05;
};

struct TeachOptions {
  int waypoints = 4;       // far-apart navigable points visited in order, [2, 64]
  double step_m = 0.25;    // distance between teach images along the path, (0, 5]
  double robot_radius = 0.2;

  template <class V>
  void Describe(V& v) {
    v(waypoints, {.name = "waypoints", .range = fields::In(2, 64), .unit = "points",
                  .doc = "far-apart navigable points visited in order"});
    v(step_m, {.name = "step_m", .range = fields::OpenClosed(0, 5), .unit = "m",
               .doc = "distance between teach images along the path", .alias = "step"});
    v(robot_radius, {.name = "robot_radius", .range = fields::OpenClosed(0, 1), .unit = "m",
                     .doc = "the robot's radius the path keeps clear of walls and objects"});
  }
  // Messages name "teach <field>".
  bool IsValid(std::string* error) const;
};

struct TeachRun {
  std::vector<Pose2D> poses;     // one per image, yaw along the path
  std::vector<double> path_m;    // cumulative path length at each pose
  std::vector<cv::Point2d> waypoints;  // the points visited, in order
  TeachOptions options;          // what planned it (written to poses.json)
};

// Chooses far-apart waypoints (seeded by the world's seed) and drives the
// shortest grid paths between them, smoothed, sampled every step_m. In a
// changed world (WorldOptions::change > 0) the robot drives the unchanged
// world's route again: the same waypoints (each moved to the nearest free
// point when an object now stands on it), each leg planned anew in the
// changed world, so it goes around what moved and through what was removed.
TeachRun PlanTeachRun(const World& world, const TeachOptions& options);

// Writes DIR/images/%05d.png, DIR/instances/%05d.png (16-bit ids),
// DIR/categories.json, DIR/poses.json (x, y, yaw, path_m per image and the
// world/camera options, so the world can be regenerated). The format is
// what `robohop eval association` reads.
// Throws robohop::Error naming the path when a file cannot be written, or
// when the progress callback cancels.
void WriteTeachRun(const World& world, const TeachRun& run, const CameraOptions& camera,
                   const std::string& dir, const ProgressCallback& progress = {});

// A top-down image of the world (walls, objects coloured by category) with
// optional trajectories drawn on it (BGR, `pixels_per_m`); a non-zero
// `goal_instance` is ringed in red (a navigation goal).
cv::Mat DrawTopDown(const World& world, const std::vector<std::vector<Pose2D>>& trajectories,
                    double pixels_per_m = 40, int goal_instance = 0);

}  // namespace robohop::simulation
