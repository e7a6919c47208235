// World::Generate: rooms on a grid (4-7 m sides) joined by doors or short
// corridors along a snake through the grid (plus a few extra doors), and
// 20-60 objects of 13 categories placed without overlap, keeping door
// passages free and at least kClearance between obstacles so every room
// stays reachable. A change (WorldOptions::change) then moves, removes or
// replaces some of the objects under the same placement rules.
#include <algorithm>
#include <cmath>
#include <optional>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {
namespace {

constexpr double kClearance = 0.8;  // free gap between obstacles / walls (m)

struct Kind {
  const char* name;
  double hx0, hx1, hy0, hy1;  // half sizes (along the wall, away from it)
  double bottom0, bottom1, height0, height1;
  bool cylinder, wall_backed, hangs;
  int weight;
};

const Kind kKinds[] = {
    {"sofa", 0.8, 1.1, 0.4, 0.5, 0, 0, 0.75, 0.95, false, true, false, 1},
    {"bed", 0.95, 1.1, 0.75, 1.0, 0, 0, 0.5, 0.65, false, true, false, 1},
    {"shelf", 0.4, 0.7, 0.17, 0.22, 0, 0, 1.6, 2.1, false, true, false, 1},
    {"cabinet", 0.35, 0.6, 0.22, 0.3, 0, 0, 0.8, 1.2, false, true, false, 1},
    {"tv", 0.45, 0.65, 0.08, 0.12, 0.45, 0.6, 0.55, 0.75, false, true, false, 1},
    {"table", 0.5, 0.8, 0.35, 0.5, 0, 0, 0.72, 0.78, false, false, false, 1},
    {"chair", 0.22, 0.26, 0, 0, 0, 0, 0.85, 0.95, false, false, false, 3},
    {"armchair", 0.4, 0.45, 0, 0, 0, 0, 0.8, 0.9, false, false, false, 1},
    {"plant", 0.18, 0.3, 0, 0, 0, 0, 0.9, 1.6, true, false, false, 2},
    {"lamp", 0.12, 0.18, 0, 0, 0, 0, 1.4, 1.8, true, false, false, 1},
    {"bin", 0.14, 0.2, 0, 0, 0, 0, 0.4, 0.6, true, false, false, 1},
    {"crate", 0.25, 0.35, 0, 0, 0, 0, 0.4, 0.7, false, false, false, 1},
    {"painting", 0.3, 0.6, 0.02, 0.02, 1.0, 1.15, 0.5, 0.75, false, true, true, 3},
};
constexpr int kKindCount = sizeof(kKinds) / sizeof(kKinds[0]);
constexpr int kPainting = kKindCount - 1;

// Gap between two footprints, treating circles as their bounding boxes.
double BoxGap(const SimObject& a, const SimObject& b) {
  const double dx = std::max(0.0, std::abs(a.center.x - b.center.x) - a.half_extent.x - b.half_extent.x);
  const double dy = std::max(0.0, std::abs(a.center.y - b.center.y) - a.half_extent.y - b.half_extent.y);
  return std::sqrt(dx * dx + dy * dy);
}

bool Overlaps(const SimObject& o, const cv::Rect2d& r) {
  return o.center.x + o.half_extent.x > r.x && o.center.x - o.half_extent.x < r.x + r.width &&
         o.center.y + o.half_extent.y > r.y && o.center.y - o.half_extent.y < r.y + r.height;
}

class Placer {
 public:
  Placer(const std::vector<cv::Rect2d>& rooms, const std::vector<cv::Rect2d>& passages)
      : rooms_(rooms) {
    for (const cv::Rect2d& p : passages) {  // keep-out in front of each opening
      const bool along_x = p.width >= p.height;  // passage runs along x
      keep_out_.push_back(along_x ? cv::Rect2d(p.x - 1.0, p.y - 0.3, p.width + 2.0, p.height + 0.6)
                                  : cv::Rect2d(p.x - 0.3, p.y - 1.0, p.width + 0.6, p.height + 2.0));
    }
  }

  // An object already standing (the placement rules keep clear of it).
  void Add(const SimObject& o) { placed_.push_back(o); }
  // Places only farther than `distance` from `p` (none: distance 0).
  void Avoid(cv::Point2d p, double distance) { avoid_ = p, avoid_distance_ = distance; }

  // Tries to place an object of `kind` (sized like `like` when given).
  bool Place(std::mt19937& rng, const Kind& kind, const SimObject* like, SimObject* out) {
    for (int attempt = 0; attempt < 60; ++attempt) {
      SimObject o;
      o.category = kind.name;
      o.cylinder = kind.cylinder;
      double hx = Uniform(rng, kind.hx0, kind.hx1);
      double hy = kind.cylinder || kind.hy1 == 0 ? hx : Uniform(rng, kind.hy0, kind.hy1);
      if (like) {  // wall-backed kinds are longer along the wall than away
        hx = kind.wall_backed ? std::max(like->half_extent.x, like->half_extent.y) : like->half_extent.x;
        hy = kind.wall_backed ? std::min(like->half_extent.x, like->half_extent.y) : like->half_extent.y;
      }
      o.bottom = like ? like->bottom : Uniform(rng, kind.bottom0, kind.bottom1);
      o.top = like ? like->top : o.bottom + Uniform(rng, kind.height0, kind.height1);
      o.blocks_motion = !kind.hangs;
      const cv::Rect2d& room = rooms_[static_cast<std::size_t>(UniformInt(rng, 0, static_cast<int>(rooms_.size()) - 1))];
      int backing = -1;
      if (kind.wall_backed) {
        backing = UniformInt(rng, 0, 3);
        const double along = hx, away = hy;
        const bool vertical_wall = backing < 2;
        o.half_extent = vertical_wall ? cv::Point2d(away, along) : cv::Point2d(along, away);
        const double gap = kind.hangs ? 0.0 : 0.02;
        if (vertical_wall) {
          o.center.x = backing == 0 ? room.x + gap + away : room.x + room.width - gap - away;
          o.center.y = Uniform(rng, room.y + along + 0.3, room.y + room.height - along - 0.3);
        } else {
          o.center.y = backing == 2 ? room.y + gap + away : room.y + room.height - gap - away;
          o.center.x = Uniform(rng, room.x + along + 0.3, room.x + room.width - along - 0.3);
        }
      } else {
        o.half_extent = {hx, hy};
        const double m = kClearance;
        if (room.width < 2 * (hx + m) || room.height < 2 * (hy + m)) continue;
        o.center = {Uniform(rng, room.x + hx + m, room.x + room.width - hx - m),
                    Uniform(rng, room.y + hy + m, room.y + room.height - hy - m)};
      }
      if (Fits(o, room, backing)) {
        *out = o;
        placed_.push_back(o);
        return true;
      }
    }
    return false;
  }

 private:
  bool Fits(const SimObject& o, const cv::Rect2d& room, int backing) const {
    if (cv::norm(o.center - avoid_) <= avoid_distance_) return false;
    if (o.center.x - o.half_extent.x < room.x - 1e-9 ||
        o.center.x + o.half_extent.x > room.x + room.width + 1e-9 ||
        o.center.y - o.half_extent.y < room.y - 1e-9 ||
        o.center.y + o.half_extent.y > room.y + room.height + 1e-9)
      return false;
    for (const cv::Rect2d& k : keep_out_)
      if (Overlaps(o, k)) return false;
    if (o.blocks_motion && backing >= 0) {  // clear of the room's other walls
      const double gaps[4] = {o.center.x - o.half_extent.x - room.x,
                              room.x + room.width - o.center.x - o.half_extent.x,
                              o.center.y - o.half_extent.y - room.y,
                              room.y + room.height - o.center.y - o.half_extent.y};
      for (int s = 0; s < 4; ++s)
        if (s != backing && gaps[s] < kClearance) return false;
    }
    for (const SimObject& p : placed_) {
      const double gap = BoxGap(o, p);
      if (!o.blocks_motion || !p.blocks_motion) {
        if (gap < 0.15) return false;
      } else if (gap < kClearance) {
        return false;
      }
    }
    return true;
  }

  const std::vector<cv::Rect2d>& rooms_;
  std::vector<cv::Rect2d> keep_out_;
  std::vector<SimObject> placed_;
  cv::Point2d avoid_;
  double avoid_distance_ = 0;
};

int PickKind(std::mt19937& rng) {
  int total = 0;
  for (const Kind& k : kKinds) total += k.weight;
  int r = UniformInt(rng, 0, total - 1);
  for (int i = 0; i < kKindCount; ++i) {
    if (r < kKinds[i].weight) return i;
    r -= kKinds[i].weight;
  }
  return 0;
}

int KindOf(const std::string& category) {
  for (int i = 0; i < kKindCount; ++i)
    if (category == kKinds[i].name) return i;
  throw Error("world change: no kind of object is called " + category);
}

constexpr double kMinMove = 1.0;  // m, a moved object's centre goes at least this far

// The change of WorldOptions::change applied to `layout` (whose objects have
// the instance ids `ids`): round(change x objects) objects, chosen by
// change_seed, each moved (placed anew by the generator's rules, at least
// kMinMove away; removed when nowhere fits), removed, or replaced (another
// kind of the same placement, wall-backed or hanging as it was, with a new
// look, within its footprint; a painting by another painting). Kept and
// moved objects keep their ids, replacements get new ones after the largest.
std::vector<ObjectChange> ApplyChange(const WorldOptions& options, World::Layout& layout, std::vector<int>& ids) {
  std::mt19937 rng(options.change_seed * 2654435761u + options.seed * 40503u + 977u);
  const int n = static_cast<int>(layout.objects.size());
  const int count = std::min(n, static_cast<int>(std::lround(options.change * n)));
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i < count; ++i)  // the first `count` of a seeded shuffle
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(UniformInt(rng, i, n - 1))]);
  std::vector<ObjectChange> changes;
  std::vector<bool> chosen(static_cast<std::size_t>(n), false);
  for (int i = 0; i < count; ++i) {
    ObjectChange c;
    c.kind = static_cast<ObjectChange::Kind>(UniformInt(rng, 0, 2));
    c.instance_id = ids[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    changes.push_back(c);
    chosen[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = true;
  }
  // What stays where it was, and the replacements in place of theirs, stand
  // first; the moved objects are placed among them.
  Placer placer(layout.rooms, layout.passages);
  for (int k = 0; k < n; ++k)
    if (!chosen[static_cast<std::size_t>(k)]) placer.Add(layout.objects[static_cast<std::size_t>(k)]);
  World::Layout out = layout;
  out.objects.clear();
  out.object_looks.clear();
  std::vector<int> out_ids;
  std::vector<SimObject> replacements;
  std::vector<World::Look> replacement_looks;
  int next_id = *std::max_element(ids.begin(), ids.end()) + 1;
  auto index_of = [&](int id) {
    return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
  };
  for (ObjectChange& c : changes) {
    if (c.kind != ObjectChange::Kind::kReplaced) continue;
    const SimObject& old = layout.objects[index_of(c.instance_id)];
    const Kind& was = kKinds[KindOf(old.category)];
    std::vector<int> like;
    for (int k = 0; k < kKindCount; ++k)
      if (kKinds[k].name != std::string(was.name) && kKinds[k].wall_backed == was.wall_backed &&
          kKinds[k].hangs == was.hangs)
        like.push_back(k);
    const Kind& kind = like.empty() ? was : kKinds[like[static_cast<std::size_t>(UniformInt(rng, 0, static_cast<int>(like.size()) - 1))]];
    SimObject o = old;
    o.category = kind.name;
    o.cylinder = kind.cylinder;
    if (!kind.wall_backed) {  // free-standing: the new kind's size, within the old footprint
      const double hx = Uniform(rng, kind.hx0, kind.hx1);
      const double hy = kind.cylinder || kind.hy1 == 0 ? hx : Uniform(rng, kind.hy0, kind.hy1);
      o.half_extent = {std::min(hx, old.half_extent.x), std::min(hy, old.half_extent.y)};
      if (o.cylinder) o.half_extent.x = o.half_extent.y = std::min(o.half_extent.x, o.half_extent.y);
    }
    o.bottom = Uniform(rng, kind.bottom0, kind.bottom1);
    o.top = o.bottom + Uniform(rng, kind.height0, kind.height1);
    c.new_instance_id = next_id++;
    placer.Add(o);
    replacements.push_back(o);
    replacement_looks.push_back(RandomObjectLook(rng));
  }
  std::vector<std::optional<SimObject>> moved(static_cast<std::size_t>(n));
  for (ObjectChange& c : changes) {
    if (c.kind != ObjectChange::Kind::kMoved) continue;
    const SimObject& old = layout.objects[index_of(c.instance_id)];
    placer.Avoid(old.center, kMinMove);
    SimObject o;
    if (placer.Place(rng, kKinds[KindOf(old.category)], &old, &o)) {
      moved[index_of(c.instance_id)] = o;
    } else {
      c.kind = ObjectChange::Kind::kRemoved;  // nowhere else fits
    }
  }
  for (int k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (chosen[i] && !moved[i]) continue;  // removed or replaced
    out.objects.push_back(moved[i] ? *moved[i] : layout.objects[i]);
    out.object_looks.push_back(layout.object_looks[i]);
    out_ids.push_back(ids[i]);
  }
  int id = *std::max_element(ids.begin(), ids.end()) + 1;
  for (std::size_t r = 0; r < replacements.size(); ++r) {
    out.objects.push_back(replacements[r]);
    out.object_looks.push_back(replacement_looks[r]);
    out_ids.push_back(id++);
  }
  out.object_ids = out_ids;
  layout = std::move(out);
  ids = std::move(out_ids);
  return changes;
}

}  // namespace

const char* ObjectChangeName(ObjectChange::Kind kind) {
  switch (kind) {
    case ObjectChange::Kind::kMoved: return "moved";
    case ObjectChange::Kind::kRemoved: return "removed";
    case ObjectChange::Kind::kReplaced: return "replaced";
  }
  return "unknown";
}

World World::Generate(const WorldOptions& options) {
  RequireValid(options, "world options");
  std::mt19937 rng(options.seed);
  const int n = options.rooms;
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  std::vector<double> widths(cols), heights(rows), xs(cols), ys(rows), gap_x(cols), gap_y(rows);
  // Few rooms are larger, so that 20+ objects still fit.
  const double side0 = n == 1 ? 8.0 : n == 2 ? 6.0 : 4.0, side1 = n == 1 ? 10.0 : n == 2 ? 8.0 : 7.0;
  for (double& w : widths) w = Uniform(rng, side0, side1);
  for (double& h : heights) h = Uniform(rng, side0, side1);
  // The solid between neighbouring cells: a wall, or room for a corridor.
  for (double& g : gap_x) g = Uniform(rng, 0, 1) < 0.35 ? Uniform(rng, 1.5, 3.0) : 0.2;
  for (double& g : gap_y) g = Uniform(rng, 0, 1) < 0.35 ? Uniform(rng, 1.5, 3.0) : 0.2;
  for (int c = 1; c < cols; ++c) xs[c] = xs[c - 1] + widths[c - 1] + gap_x[c - 1];
  for (int r = 1; r < rows; ++r) ys[r] = ys[r - 1] + heights[r - 1] + gap_y[r - 1];

  Layout layout;
  layout.seed = options.seed;
  layout.cell_size = options.cell_size;
  std::vector<std::pair<int, int>> cell_of;  // room -> (col, row), snake order
  for (int i = 0; i < n; ++i) {
    const int r = i / cols, k = i % cols;
    const int c = (r % 2 == 0) ? k : cols - 1 - k;
    cell_of.push_back({c, r});
    layout.rooms.push_back(cv::Rect2d(xs[c], ys[r], widths[c], heights[r]));
  }
  // Openings between grid neighbours: along the snake, plus a few loops.
  auto connect = [&](int a, int b) {
    const auto [ca, ra] = cell_of[static_cast<std::size_t>(a)];
    const auto [cb, rb] = cell_of[static_cast<std::size_t>(b)];
    const cv::Rect2d& A = layout.rooms[static_cast<std::size_t>(a)];
    const cv::Rect2d& B = layout.rooms[static_cast<std::size_t>(b)];
    if (ra == rb) {  // side by side: the opening runs along x
      const cv::Rect2d& L = ca < cb ? A : B;
      const cv::Rect2d& R = ca < cb ? B : A;
      const double gap = R.x - (L.x + L.width);
      const double w = gap > 0.5 ? Uniform(rng, 1.2, 1.6) : Uniform(rng, 1.0, 1.2);
      const double y = Uniform(rng, L.y + 0.6, L.y + L.height - 0.6 - w);
      layout.passages.push_back(cv::Rect2d(L.x + L.width, y, gap, w));
    } else {
      const cv::Rect2d& D = ra < rb ? A : B;
      const cv::Rect2d& U = ra < rb ? B : A;
      const double gap = U.y - (D.y + D.height);
      const double w = gap > 0.5 ? Uniform(rng, 1.2, 1.6) : Uniform(rng, 1.0, 1.2);
      const double x = Uniform(rng, D.x + 0.6, D.x + D.width - 0.6 - w);
      layout.passages.push_back(cv::Rect2d(x, D.y + D.height, w, gap));
    }
  };
  for (int i = 0; i + 1 < n; ++i) connect(i, i + 1);
  for (int a = 0; a < n; ++a)
    for (int b = a + 2; b < n; ++b) {
      const auto [ca, ra] = cell_of[static_cast<std::size_t>(a)];
      const auto [cb, rb] = cell_of[static_cast<std::size_t>(b)];
      if (std::abs(ca - cb) + std::abs(ra - rb) == 1 && Uniform(rng, 0, 1) < 0.3) connect(a, b);
    }

  // Objects: every category once first (when the count allows), then
  // weighted picks; repeats of a category often copy an earlier instance
  // (same size and look: aliasing).
  const int target = UniformInt(rng, options.min_objects, options.max_objects);
  std::vector<int> order(kKindCount);
  for (int i = 0; i < kKindCount; ++i) order[static_cast<std::size_t>(i)] = i;
  for (int i = kKindCount - 1; i > 0; --i) std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(UniformInt(rng, 0, i))]);
  Placer placer(layout.rooms, layout.passages);
  for (int attempt = 0; static_cast<int>(layout.objects.size()) < target && attempt < 8 * target + 40; ++attempt) {
    const int wanted = attempt < kKindCount ? order[static_cast<std::size_t>(attempt)] : PickKind(rng);
    int kind = wanted;
    std::vector<std::size_t> same;
    for (std::size_t k = 0; k < layout.objects.size(); ++k)
      if (layout.objects[k].category == kKinds[kind].name) same.push_back(k);
    const bool copy = !same.empty() && Uniform(rng, 0, 1) < 0.5;
    const std::size_t source = copy ? same[static_cast<std::size_t>(UniformInt(rng, 0, static_cast<int>(same.size()) - 1))] : 0;
    const SimObject* like = copy ? &layout.objects[source] : nullptr;
    SimObject o;
    bool ok = placer.Place(rng, kKinds[kind], like, &o);
    if (!ok && kind != kPainting) {
      kind = kPainting;
      ok = placer.Place(rng, kKinds[kind], nullptr, &o);
    }
    if (!ok) continue;
    const World::Look look = like && kind == wanted ? layout.object_looks[source] : RandomObjectLook(rng);
    layout.objects.push_back(o);
    layout.object_looks.push_back(look);
  }
  Require(static_cast<int>(layout.objects.size()) >= options.min_objects,
          "world options: only " + std::to_string(layout.objects.size()) + " of min_objects=" +
              std::to_string(options.min_objects) + " objects fit in " + std::to_string(n) +
              " rooms; use more rooms or fewer objects");
  World w = FromLayout(layout);
  if (options.change > 0 && !layout.objects.empty()) {
    std::vector<int> ids;
    for (const SimObject& o : w.objects()) ids.push_back(o.instance_id);
    std::vector<ObjectChange> changes = ApplyChange(options, layout, ids);
    w = FromLayout(layout);
    w.changes_ = std::move(changes);
  }
  w.options_ = options;
  return w;
}

}  // namespace robohop::simulation
