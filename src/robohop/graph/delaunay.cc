// Delaunay triangulation by Guibas & Stolfi's divide and conquer on a
// quad-edge structure, with exact integer predicates.
//
// Robustness: coordinates, relative to the bounding box corner, are scaled
// by a power of two (the same for x and y, so circles stay circles) such that
// the larger side spans < 2^30 and rounded to integers; orientation is then
// exact in int64 and the in-circle test exact in __int128. Dyadic inputs
// (integers, halves, float pixel centroids of images < 1024 px ...) are kept
// exactly, so their collinear and co-circular configurations survive; other
// points move by at most 2^-31 of the extent. Points that round to the same
// integers are duplicates: only the first
// one (lowest index) is triangulated and each other one gets a single edge to
// it, so no point is isolated. Co-circular points (a square) get exactly one
// diagonal; all-collinear points come out as a chain in sorted order.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"

namespace robohop {
namespace {

using i64 = std::int64_t;
using i128 = __int128;

constexpr int kGridBits = 30;  // snapped coordinates lie in [0, 2^30)

// Quad-edge store: edge record r owns quarter-edges 4r..4r+3; quarter 4r is
// the primal edge org -> dest, 4r+2 its reverse, 4r+1 / 4r+3 the duals.
class Triangulator {
 public:
  Triangulator(const std::vector<i64>& x, const std::vector<i64>& y) : x_(x), y_(y) {
    const std::size_t n = x.size();
    const std::size_t max_edges = 3 * n + 8;  // a triangulation has <= 3n - 6 edges
    onext_.reserve(4 * max_edges);
    org_.reserve(4 * max_edges);
    alive_.reserve(max_edges);
  }

  void Run() { Build(0, static_cast<int>(x_.size()) - 1); }

  // Appends the surviving edges as (sorted index, sorted index) pairs.
  void Edges(std::vector<std::pair<int, int>>* out) const {
    for (std::size_t r = 0; r < alive_.size(); ++r)
      if (alive_[r]) out->emplace_back(org_[4 * r], org_[4 * r + 2]);
  }

 private:
  static int Rot(int e) { return (e & ~3) | ((e + 1) & 3); }
  static int InvRot(int e) { return (e & ~3) | ((e + 3) & 3); }
  static int Rev(int e) { return e ^ 2; }
  int Onext(int e) const { return onext_[e]; }
  int Oprev(int e) const { return Rot(onext_[Rot(e)]); }
  int Lnext(int e) const { return Rot(onext_[InvRot(e)]); }
  int Org(int e) const { return org_[e]; }
  int Dest(int e) const { return org_[Rev(e)]; }

  int MakeEdge(int a, int b) {
    const int e = static_cast<int>(onext_.size());
    onext_.insert(onext_.end(), {e, e + 3, e + 2, e + 1});
    org_.insert(org_.end(), {a, -1, b, -1});
    alive_.push_back(1);
    return e;
  }
  void Splice(int a, int b) {
    const int alpha = Rot(onext_[a]), beta = Rot(onext_[b]);
    std::swap(onext_[alpha], onext_[beta]);
    std::swap(onext_[a], onext_[b]);
  }
  void DeleteEdge(int e) {
    Splice(e, Oprev(e));
    Splice(Rev(e), Oprev(Rev(e)));
    alive_[e >> 2] = 0;
  }
  int Connect(int a, int b) {
    const int e = MakeEdge(Dest(a), Org(b));
    Splice(e, Lnext(a));
    Splice(Rev(e), b);
    return e;
  }

  // Twice the signed area of (p, a, b): > 0 when counter-clockwise.
  i64 Cross(int p, int a, int b) const {
    return (x_[a] - x_[p]) * (y_[b] - y_[p]) - (y_[a] - y_[p]) * (x_[b] - x_[p]);
  }
  bool LeftOf(int p, int e) const { return Cross(p, Org(e), Dest(e)) > 0; }
  bool RightOf(int p, int e) const { return Cross(p, Org(e), Dest(e)) < 0; }
  // True when d lies strictly inside the circle through a, b, c (a, b, c
  // counter-clockwise). |differences| < 2^30, lifts < 2^61, minors < 2^61:
  // every product < 2^122, the sum < 2^124, exact in 128 bits.
  bool InCircle(int a, int b, int c, int d) const {
    const i64 adx = x_[a] - x_[d], ady = y_[a] - y_[d];
    const i64 bdx = x_[b] - x_[d], bdy = y_[b] - y_[d];
    const i64 cdx = x_[c] - x_[d], cdy = y_[c] - y_[d];
    const i128 alift = static_cast<i128>(adx * adx + ady * ady);
    const i128 blift = static_cast<i128>(bdx * bdx + bdy * bdy);
    const i128 clift = static_cast<i128>(cdx * cdx + cdy * cdy);
    const i128 det = alift * static_cast<i128>(bdx * cdy - cdx * bdy) +
                     blift * static_cast<i128>(cdx * ady - adx * cdy) +
                     clift * static_cast<i128>(adx * bdy - bdx * ady);
    return det > 0;
  }

  // Triangulates sorted points l..r; returns (ccw hull edge out of the
  // leftmost point, cw hull edge out of the rightmost point).
  std::pair<int, int> Build(int l, int r) {
    if (r - l + 1 == 2) {
      const int e = MakeEdge(l, r);
      return {e, Rev(e)};
    }
    if (r - l + 1 == 3) {
      const int a = MakeEdge(l, l + 1), b = MakeEdge(l + 1, r);
      Splice(Rev(a), b);
      const i64 sg = Cross(l, l + 1, r);
      if (sg == 0) return {a, Rev(b)};  // collinear: a chain
      const int c = Connect(b, a);
      if (sg > 0) return {a, Rev(b)};
      return {Rev(c), c};
    }
    const int mid = (l + r) / 2;
    auto [ldo, ldi] = Build(l, mid);
    auto [rdi, rdo] = Build(mid + 1, r);
    // Lower common tangent.
    while (true) {
      if (LeftOf(Org(rdi), ldi)) { ldi = Lnext(ldi); continue; }
      if (RightOf(Org(ldi), rdi)) { rdi = Onext(Rev(rdi)); continue; }
      break;
    }
    int basel = Connect(Rev(rdi), ldi);
    auto valid = [&](int e) { return RightOf(Dest(e), basel); };
    if (Org(ldi) == Org(ldo)) ldo = Rev(basel);
    if (Org(rdi) == Org(rdo)) rdo = basel;
    // Zip the two halves together bottom to top.
    while (true) {
      int lcand = Onext(Rev(basel));
      if (valid(lcand)) {
        while (InCircle(Dest(basel), Org(basel), Dest(lcand), Dest(Onext(lcand)))) {
          const int t = Onext(lcand);
          DeleteEdge(lcand);
          lcand = t;
        }
      }
      int rcand = Oprev(basel);
      if (valid(rcand)) {
        while (InCircle(Dest(basel), Org(basel), Dest(rcand), Dest(Oprev(rcand)))) {
          const int t = Oprev(rcand);
          DeleteEdge(rcand);
          rcand = t;
        }
      }
      const bool lv = valid(lcand), rv = valid(rcand);
      if (!lv && !rv) break;
      if (!lv || (rv && InCircle(Dest(lcand), Org(lcand), Org(rcand), Dest(rcand))))
        basel = Connect(rcand, Rev(basel));
      else
        basel = Connect(Rev(basel), Rev(lcand));
    }
    return {ldo, rdo};
  }

  const std::vector<i64>& x_;
  const std::vector<i64>& y_;
  std::vector<int> onext_;
  std::vector<int> org_;
  std::vector<std::uint8_t> alive_;
};

}  // namespace

std::vector<std::pair<int, int>> DelaunayEdges(const std::vector<float>& xs,
                                               const std::vector<float>& ys) {
  Require(xs.size() == ys.size(), "DelaunayEdges: xs has " + std::to_string(xs.size()) +
                                      " values but ys has " + std::to_string(ys.size()));
  const int n = static_cast<int>(xs.size());
  double min_x = 0, max_x = 0, min_y = 0, max_y = 0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(xs[i]) || !std::isfinite(ys[i]))  // message built only on failure
      throw Error("DelaunayEdges: point " + std::to_string(i) + " has a non-finite coordinate");
    if (i == 0 || xs[i] < min_x) min_x = xs[i];
    if (i == 0 || xs[i] > max_x) max_x = xs[i];
    if (i == 0 || ys[i] < min_y) min_y = ys[i];
    if (i == 0 || ys[i] > max_y) max_y = ys[i];
  }
  std::vector<std::pair<int, int>> edges;
  if (n <= 3) {  // the complete graph
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) edges.emplace_back(i, j);
    return edges;
  }
  const double extent = std::max(max_x - min_x, max_y - min_y);
  int exponent = 0;
  std::frexp(extent, &exponent);  // extent < 2^exponent
  const double scale = extent > 0 ? std::ldexp(1.0, kGridBits - exponent) : 0.0;
  std::vector<i64> qx(n), qy(n);
  for (int i = 0; i < n; ++i) {
    qx[i] = std::llround((xs[i] - min_x) * scale);
    qy[i] = std::llround((ys[i] - min_y) * scale);
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (qx[a] != qx[b]) return qx[a] < qx[b];
    if (qy[a] != qy[b]) return qy[a] < qy[b];
    return a < b;
  });
  // Unique points in sorted order; duplicates join their first twin.
  std::vector<i64> ux, uy;
  std::vector<int> original;  // unique index -> input index
  ux.reserve(n);
  uy.reserve(n);
  original.reserve(n);
  for (int k = 0; k < n; ++k) {
    const int i = order[k];
    if (!original.empty() && qx[i] == ux.back() && qy[i] == uy.back()) {
      edges.emplace_back(std::min(original.back(), i), std::max(original.back(), i));
      continue;
    }
    ux.push_back(qx[i]);
    uy.push_back(qy[i]);
    original.push_back(i);
  }
  if (original.size() >= 2) {
    Triangulator tri(ux, uy);
    tri.Run();
    std::vector<std::pair<int, int>> local;
    tri.Edges(&local);
    for (auto [a, b] : local) {
      const int i = original[a], j = original[b];
      edges.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace robohop
