// World: building from an explicit layout (walls derived as the boundary of
// the union of free rectangles), queries (categories, free space, occupancy).
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {
namespace {

constexpr double kEps = 1e-9;

struct Interval {
  double a, b;
};

// Removes [c, d] from every interval of `parts`.
void Subtract(std::vector<Interval>& parts, double c, double d) {
  std::vector<Interval> out;
  for (const Interval& p : parts) {
    if (d <= p.a || c >= p.b) {
      out.push_back(p);
      continue;
    }
    if (c > p.a) out.push_back({p.a, c});
    if (d < p.b) out.push_back({d, p.b});
  }
  parts.swap(out);
}

double X0(const cv::Rect2d& r) { return r.x; }
double X1(const cv::Rect2d& r) { return r.x + r.width; }
double Y0(const cv::Rect2d& r) { return r.y; }
double Y1(const cv::Rect2d& r) { return r.y + r.height; }

bool Touches(const cv::Rect2d& a, const cv::Rect2d& b) {
  return X0(a) <= X1(b) + kEps && X0(b) <= X1(a) + kEps && Y0(a) <= Y1(b) + kEps &&
         Y0(b) <= Y1(a) + kEps;
}

// Does a free rectangle contain the point just outside side `side` of `r`
// at coordinate `along`? Used to cut wall segments where free space goes on.
bool CoversOutside(const cv::Rect2d& j, int side, double line) {
  switch (side) {
    case 0: return X0(j) < line - kEps && X1(j) > line - kEps;  // left: x < line
    case 1: return X0(j) < line + kEps && X1(j) > line + kEps;  // right: x > line
    case 2: return Y0(j) < line - kEps && Y1(j) > line - kEps;  // bottom: y < line
    default: return Y0(j) < line + kEps && Y1(j) > line + kEps; // top: y > line
  }
}

double SegmentDistance(const World::Wall& w, double x, double y) {
  const double dx = w.b.x - w.a.x, dy = w.b.y - w.a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((x - w.a.x) * dx + (y - w.a.y) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  const double px = w.a.x + t * dx - x, py = w.a.y + t * dy - y;
  return std::sqrt(px * px + py * py);
}

}  // namespace

double ObjectDistance(const SimObject& o, double x, double y) {
  if (o.cylinder) {
    return std::max(0.0, std::hypot(x - o.center.x, y - o.center.y) - o.half_extent.x);
  }
  const double dx = std::max(0.0, std::abs(x - o.center.x) - o.half_extent.x);
  const double dy = std::max(0.0, std::abs(y - o.center.y) - o.half_extent.y);
  return std::sqrt(dx * dx + dy * dy);
}

World World::FromLayout(const Layout& layout) {
  Require(!layout.rooms.empty(), "world layout: at least one room is needed");
  Require(layout.cell_size >= 0.01 && layout.cell_size <= 0.5,
          "world layout: cell_size must be in [0.01, 0.5]");
  Require(layout.object_looks.empty() || layout.object_looks.size() == layout.objects.size(),
          "world layout: object_looks must be empty or one per object");
  Require(layout.object_ids.empty() || layout.object_ids.size() == layout.objects.size(),
          "world layout: object_ids must be empty or one per object");
  World w;
  w.options_.cell_size = layout.cell_size;
  w.options_.seed = layout.seed;
  w.options_.rooms = static_cast<int>(layout.rooms.size());
  w.rooms_ = layout.rooms;
  w.passages_ = layout.passages;
  std::vector<cv::Rect2d> areas = layout.rooms;
  // Wall groups: one per room and one per passage (its own ids), each with
  // the look of a room (a passage takes the first room it touches).
  std::vector<int> group, look_room;
  for (std::size_t i = 0; i < layout.rooms.size(); ++i) {
    group.push_back(static_cast<int>(i));
    look_room.push_back(static_cast<int>(i));
  }
  for (const cv::Rect2d& p : layout.passages) {
    int g = 0;
    for (std::size_t i = 0; i < layout.rooms.size(); ++i)
      if (Touches(p, layout.rooms[i])) { g = static_cast<int>(i); break; }
    group.push_back(static_cast<int>(areas.size()));
    look_room.push_back(g);
    areas.push_back(p);
  }
  for (const cv::Rect2d& r : areas)
    Require(r.width > 0 && r.height > 0 && std::isfinite(r.x) && std::isfinite(r.y),
            "world layout: rooms and passages need a positive finite size");

  // Walls: each rectangle side minus where another rectangle continues the
  // free space beyond it.
  std::map<int, std::vector<Wall>> by_key;  // key = group * 4 + side
  for (std::size_t i = 0; i < areas.size(); ++i) {
    const cv::Rect2d& r = areas[i];
    for (int side = 0; side < 4; ++side) {
      const bool vertical = side < 2;
      const double line = side == 0 ? X0(r) : side == 1 ? X1(r) : side == 2 ? Y0(r) : Y1(r);
      std::vector<Interval> parts{vertical ? Interval{Y0(r), Y1(r)} : Interval{X0(r), X1(r)}};
      for (std::size_t j = 0; j < areas.size(); ++j) {
        if (j == i || !CoversOutside(areas[j], side, line)) continue;
        if (vertical) Subtract(parts, Y0(areas[j]), Y1(areas[j]));
        else Subtract(parts, X0(areas[j]), X1(areas[j]));
      }
      for (const Interval& p : parts) {
        if (p.b - p.a < 1e-6) continue;
        Wall wall;
        wall.a = vertical ? cv::Point2d(line, p.a) : cv::Point2d(p.a, line);
        wall.b = vertical ? cv::Point2d(line, p.b) : cv::Point2d(p.b, line);
        wall.instance_id = group[i];  // the room, for the looks below
        by_key[group[i] * 4 + side].push_back(wall);
      }
    }
  }

  std::mt19937 rng(layout.seed * 2654435761u + 12345u);
  w.categories_ = {{1, "floor"}, {2, "ceiling"}};
  w.looks_.resize(3);
  w.looks_[1] = Look{cv::Vec3b(150, 175, 190), 8, 0.6, cv::Vec3b(120, 140, 160)};
  w.looks_[2] = Look{cv::Vec3b(225, 228, 230), 6, 0.5, cv::Vec3b(205, 210, 214)};
  std::vector<Look> room_looks;
  for (std::size_t g = 0; g < layout.rooms.size(); ++g) room_looks.push_back(RandomWallLook(rng));
  int next_id = 3;
  for (auto& [key, walls] : by_key) {
    const int id = next_id++;
    w.categories_.push_back({id, "wall"});
    Look look = room_looks[static_cast<std::size_t>(look_room[static_cast<std::size_t>(key / 4)])];
    const double side_shade = (key % 4) < 2 ? 0.93 : 1.0;
    for (int c = 0; c < 3; ++c) {
      look.colour[c] = static_cast<std::uint8_t>(look.colour[c] * side_shade);
      look.colour2[c] = static_cast<std::uint8_t>(look.colour2[c] * side_shade);
    }
    w.looks_.push_back(look);
    for (Wall& wall : walls) {
      wall.instance_id = id;
      w.walls_.push_back(wall);
    }
  }
  for (std::size_t k = 0; k < layout.objects.size(); ++k) {
    SimObject o = layout.objects[k];
    Require(o.half_extent.x > 0 && (o.cylinder || o.half_extent.y > 0) && o.top > o.bottom &&
                !o.category.empty() && !IsStuff(o.category),
            "world layout: object " + std::to_string(k) +
                " needs a positive size, top > bottom and a non-stuff category");
    if (o.cylinder) o.half_extent.y = o.half_extent.x;
    if (!layout.object_ids.empty()) {
      Require(layout.object_ids[k] >= next_id,
              "world layout: object_ids must increase and lie above the walls' ids, object " + std::to_string(k) +
                  " has " + std::to_string(layout.object_ids[k]));
      next_id = layout.object_ids[k];
    }
    o.instance_id = next_id++;
    w.categories_.push_back({o.instance_id, o.category});
    w.looks_.resize(static_cast<std::size_t>(o.instance_id));  // ids left out keep a default look
    w.looks_.push_back(layout.object_looks.empty() ? RandomObjectLook(rng)
                                                   : layout.object_looks[k]);
    w.objects_.push_back(o);
  }
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const cv::Rect2d& r : areas) {
    x0 = std::min(x0, X0(r)); y0 = std::min(y0, Y0(r));
    x1 = std::max(x1, X1(r)); y1 = std::max(y1, Y1(r));
  }
  const double margin = 0.5;
  w.origin_ = {x0 - margin, y0 - margin};
  w.extent_ = {x1 - x0 + 2 * margin, y1 - y0 + 2 * margin};
  return w;
}

bool WorldOptions::IsValid(std::string* error) const {
  if (!fields::CheckRanges(*this, error)) return false;
  if (max_objects < min_objects) {
    if (error) *error = "max_objects must be in [min_objects, 200], got " + std::to_string(max_objects) +
                        " < min_objects " + std::to_string(min_objects);
    return false;
  }
  return true;
}

const std::string& World::CategoryOf(int instance_id) const {
  auto it = std::lower_bound(categories_.begin(), categories_.end(), instance_id,
                             [](const auto& c, int id) { return c.first < id; });
  Require(it != categories_.end() && it->first == instance_id,
          "unknown instance id " + std::to_string(instance_id));
  return it->second;
}

std::vector<std::pair<int, std::string>> World::Categories() const { return categories_; }

bool World::IsStuff(const std::string& category) {
  return category == "floor" || category == "ceiling" || category == "wall";
}

const World::Look& World::LookOf(int instance_id) const {
  Require(instance_id > 0 && instance_id < static_cast<int>(looks_.size()),
          "unknown instance id " + std::to_string(instance_id));
  return looks_[static_cast<std::size_t>(instance_id)];
}

const SimObject* World::FindObject(int instance_id) const {
  for (const SimObject& o : objects_)
    if (o.instance_id == instance_id) return &o;
  return nullptr;
}

int World::RoomOf(cv::Point2d p) const {
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    const cv::Rect2d& r = rooms_[i];
    if (p.x >= X0(r) && p.x <= X1(r) && p.y >= Y0(r) && p.y <= Y1(r)) return static_cast<int>(i);
  }
  return -1;
}

bool World::InFreeArea(double x, double y) const {
  for (const auto* list : {&rooms_, &passages_})
    for (const cv::Rect2d& r : *list)
      if (x >= X0(r) && x <= X1(r) && y >= Y0(r) && y <= Y1(r)) return true;
  return false;
}

bool World::IsFree(double x, double y, double radius) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !InFreeArea(x, y)) return false;
  for (const Wall& w : walls_)
    if (SegmentDistance(w, x, y) < radius) return false;
  for (const SimObject& o : objects_)
    if (o.blocks_motion && ObjectDistance(o, x, y) < radius) return false;
  return true;
}

cv::Point2d World::Origin() const { return origin_; }
cv::Size2d World::Extent() const { return extent_; }

cv::Mat World::Occupancy(double radius) const {
  const double cell = options_.cell_size;
  const int cols = static_cast<int>(std::ceil(extent_.width / cell));
  const int rows = static_cast<int>(std::ceil(extent_.height / cell));
  cv::Mat grid(rows, cols, CV_8U, cv::Scalar(255));
  for (int r = 0; r < rows; ++r) {
    const double y = origin_.y + (r + 0.5) * cell;
    auto* row = grid.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) {
      const double x = origin_.x + (c + 0.5) * cell;
      if (IsFree(x, y, radius)) row[c] = 0;
    }
  }
  return grid;
}

}  // namespace robohop::simulation
