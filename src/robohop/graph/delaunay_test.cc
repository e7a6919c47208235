#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"

namespace robohop {
namespace {

using EdgeSet = std::set<std::pair<int, int>>;
using Points = std::vector<std::pair<double, double>>;

std::vector<std::pair<int, int>> Tri(const Points& p) {
  std::vector<float> xs, ys;
  for (auto [x, y] : p) xs.push_back(static_cast<float>(x)), ys.push_back(static_cast<float>(y));
  return DelaunayEdges(xs, ys);
}

EdgeSet AsSet(const std::vector<std::pair<int, int>>& e) { return EdgeSet(e.begin(), e.end()); }

double Orient(const Points& p, int a, int b, int c) {
  return (p[b].first - p[a].first) * (p[c].second - p[a].second) -
         (p[b].second - p[a].second) * (p[c].first - p[a].first);
}

// Number of points on the convex hull boundary; `with_collinear` also counts
// points lying inside hull edges (they are vertices of any triangulation).
int HullCount(const Points& p, bool with_collinear) {
  std::vector<int> idx(p.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return p[a] < p[b]; });
  std::vector<int> hull;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t base = hull.size();
    for (int i : idx) {
      while (hull.size() >= base + 2) {
        const double o = Orient(p, hull[hull.size() - 2], hull.back(), i);
        if (o < 0 || (o == 0 && !with_collinear)) hull.pop_back(); else break;
      }
      hull.push_back(i);
    }
    hull.pop_back();
    std::reverse(idx.begin(), idx.end());
  }
  return static_cast<int>(std::set<int>(hull.begin(), hull.end()).size());
}

bool InsideTriangle(const Points& p, int a, int b, int c, int d) {
  const double s = Orient(p, a, b, c) > 0 ? 1 : -1;
  return s * Orient(p, a, b, d) > 0 && s * Orient(p, b, c, d) > 0 && s * Orient(p, c, a, d) > 0;
}

// > 0 when d is inside the circumcircle of (a, b, c), any orientation.
double InCircle(const Points& p, int a, int b, int c, int d) {
  const double adx = p[a].first - p[d].first, ady = p[a].second - p[d].second;
  const double bdx = p[b].first - p[d].first, bdy = p[b].second - p[d].second;
  const double cdx = p[c].first - p[d].first, cdy = p[c].second - p[d].second;
  const double det = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) +
                     (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy) +
                     (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
  return Orient(p, a, b, c) > 0 ? det : -det;
}

bool ProperCross(const Points& p, std::pair<int, int> e, std::pair<int, int> f) {
  if (e.first == f.first || e.first == f.second || e.second == f.first || e.second == f.second)
    return false;
  const double o1 = Orient(p, e.first, e.second, f.first), o2 = Orient(p, e.first, e.second, f.second);
  const double o3 = Orient(p, f.first, f.second, e.first), o4 = Orient(p, f.first, f.second, e.second);
  return ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
}

// Checks that `edges` is a Delaunay triangulation of distinct points `p`:
// Euler counts, no crossings, every face's circumcircle empty (up to `tol`
// relative to the squared extent).
void ExpectDelaunay(const Points& p, const std::vector<std::pair<int, int>>& edges,
                    int hull_with_collinear, double tol) {
  const int n = static_cast<int>(p.size());
  ASSERT_EQ(static_cast<int>(edges.size()), 3 * n - 3 - hull_with_collinear);
  std::vector<std::set<int>> adj(n);
  for (auto [a, b] : edges) {
    ASSERT_LT(a, b);
    adj[a].insert(b);
    adj[b].insert(a);
  }
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j)
      ASSERT_FALSE(ProperCross(p, edges[i], edges[j]));
  int faces = 0;
  for (auto [a, b] : edges)
    for (int c : adj[a]) {
      if (c <= b || !adj[b].count(c)) continue;
      bool empty = true;
      for (int d = 0; d < n && empty; ++d)
        if (d != a && d != b && d != c && InsideTriangle(p, a, b, c, d)) empty = false;
      if (!empty) continue;  // a separating 3-cycle, not a face
      ++faces;
      for (int d = 0; d < n; ++d)
        if (d != a && d != b && d != c) {
          ASSERT_LE(InCircle(p, a, b, c, d), tol) << "point " << d << " in circle " << a << " "
                                                  << b << " " << c;
        }
    }
  EXPECT_EQ(faces, 2 * n - 2 - hull_with_collinear);
}

TEST(Delaunay, FewPointsAreComplete) {
  EXPECT_TRUE(Tri({}).empty());
  EXPECT_TRUE(Tri({{1, 2}}).empty());
  EXPECT_EQ(AsSet(Tri({{0, 0}, {5, 5}})), (EdgeSet{{0, 1}}));
  EXPECT_EQ(AsSet(Tri({{0, 0}, {5, 0}, {1, 4}})), (EdgeSet{{0, 1}, {0, 2}, {1, 2}}));
  // The header's contract: three or fewer points give the complete graph.
  EXPECT_EQ(Tri({{0, 0}, {1, 0}, {2, 0}}).size(), 3u);
}

TEST(Delaunay, SquareHasOneDiagonal) {
  const auto e = AsSet(Tri({{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  EXPECT_EQ(e.size(), 5u);
  for (auto side : EdgeSet{{0, 1}, {1, 2}, {2, 3}, {0, 3}}) EXPECT_TRUE(e.count(side));
  EXPECT_EQ(e.count({0, 2}) + e.count({1, 3}), 1u);
}

TEST(Delaunay, SquareWithCentre) {
  const auto e = AsSet(Tri({{0, 0}, {10, 0}, {10, 10}, {0, 10}, {5, 5}}));
  EXPECT_EQ(e, (EdgeSet{{0, 1}, {1, 2}, {2, 3}, {0, 3}, {0, 4}, {1, 4}, {2, 4}, {3, 4}}));
}

TEST(Delaunay, PentagonWithCentre) {
  Points p;
  for (int k = 0; k < 5; ++k)
    p.emplace_back(100 + 50 * std::cos(2 * M_PI * k / 5), 100 + 50 * std::sin(2 * M_PI * k / 5));
  p.emplace_back(100, 100);
  EdgeSet expected;
  for (int k = 0; k < 5; ++k) {
    expected.insert({std::min(k, (k + 1) % 5), std::max(k, (k + 1) % 5)});
    expected.insert({k, 5});
  }
  EXPECT_EQ(AsSet(Tri(p)), expected);
}

TEST(Delaunay, CollinearPointsFormASortedChain) {
  std::mt19937 rng(3);
  for (int n : {4, 5, 17}) {
    std::vector<int> xs(n);
    std::iota(xs.begin(), xs.end(), 0);
    std::shuffle(xs.begin(), xs.end(), rng);
    Points p;
    for (int x : xs) p.emplace_back(3.0 * x + 1, 2.0 * x + 7);  // along a slanted line
    EdgeSet expected;
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return xs[a] < xs[b]; });
    for (int k = 0; k + 1 < n; ++k)
      expected.insert({std::min(order[k], order[k + 1]), std::max(order[k], order[k + 1])});
    EXPECT_EQ(AsSet(Tri(p)), expected) << n;
  }
  // Vertical line (equal x): sorted by y.
  EXPECT_EQ(AsSet(Tri({{5, 3}, {5, 0}, {5, 2}, {5, 1}})), (EdgeSet{{1, 3}, {2, 3}, {0, 2}}));
}

TEST(Delaunay, DuplicatesJoinTheirTwin) {
  // Square with corner 0 repeated as 4 and corner 2 as 5 and 6.
  const auto e = AsSet(Tri({{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0}, {10, 10}, {10, 10}}));
  EXPECT_TRUE(e.count({0, 4}));
  EXPECT_TRUE(e.count({2, 5}));
  EXPECT_TRUE(e.count({2, 6}));
  EdgeSet core;
  for (auto [a, b] : e)
    if (a < 4 && b < 4) core.emplace(a, b);
  EXPECT_EQ(core.size(), 5u);  // the square's triangulation is unchanged
  EXPECT_EQ(e.size(), 8u);
  // All points equal: a star on the first one, nothing isolated.
  EXPECT_EQ(AsSet(Tri({{1, 1}, {1, 1}, {1, 1}, {1, 1}})), (EdgeSet{{0, 1}, {0, 2}, {0, 3}}));
  // Two distinct positions only.
  EXPECT_EQ(AsSet(Tri({{0, 0}, {1, 1}, {0, 0}, {1, 1}})), (EdgeSet{{0, 1}, {0, 2}, {1, 3}}));
}

TEST(Delaunay, RejectsBadInput) {
  EXPECT_THROW(DelaunayEdges({1, 2}, {1}), Error);
  EXPECT_THROW(DelaunayEdges({1, 2, NAN, 4}, {1, 2, 3, 4}), Error);
}

TEST(Delaunay, RandomPointsAreDelaunay) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 4 + static_cast<int>(rng() % 120);
    std::uniform_real_distribution<float> u(0.f, 960.f);
    Points p;
    for (int i = 0; i < n; ++i) {
      const float x = u(rng), y = u(rng) * 0.5625f;
      p.emplace_back(x, y);
    }
    const auto edges = Tri(p);
    ExpectDelaunay(p, edges, HullCount(p, false), 1e-6 * 960.0 * 960.0 * 960.0 * 960.0);
    // General position: strict and collinear hull counts agree.
    EXPECT_EQ(HullCount(p, false), HullCount(p, true));
  }
}

TEST(Delaunay, DegenerateGridsAreTriangulations) {
  // Integer grids: many collinear and co-circular quadruples; exact checks.
  for (auto [w, h] : {std::pair{2, 2}, {3, 3}, {5, 4}, {7, 7}, {1, 6}}) {
    Points p;
    for (int i = 0; i < w; ++i)
      for (int j = 0; j < h; ++j) p.emplace_back(i * 8, j * 8);
    const auto edges = Tri(p);
    if (w == 1) {
      EXPECT_EQ(static_cast<int>(edges.size()), h - 1);
      continue;
    }
    ExpectDelaunay(p, edges, HullCount(p, true), 0.0);
  }
}

TEST(Delaunay, RandomDegenerateSubsetsOfAGrid) {
  // Distinct points of a 7x7 integer grid: collinear runs, co-circular
  // quadruples, collinear hull sides. Exact checks.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    std::set<std::pair<int, int>> cells;
    const int n = 4 + static_cast<int>(rng() % 30);
    while (static_cast<int>(cells.size()) < n)
      cells.insert({static_cast<int>(rng() % 7), static_cast<int>(rng() % 7)});
    Points p;
    for (auto [x, y] : cells) p.emplace_back(x * 0.5, y * 0.5 + 100);
    std::shuffle(p.begin(), p.end(), rng);
    const auto edges = Tri(p);
    bool collinear = true;
    for (int i = 2; i < n; ++i) collinear = collinear && Orient(p, 0, 1, i) == 0;
    if (collinear) {
      EXPECT_EQ(static_cast<int>(edges.size()), n - 1);
      continue;
    }
    ExpectDelaunay(p, edges, HullCount(p, true), 0.0);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(Delaunay, NearlyCocircularPoints) {
  Points p;
  for (int k = 0; k < 64; ++k)
    p.emplace_back(480 + 200 * std::cos(2 * M_PI * k / 64), 270 + 200 * std::sin(2 * M_PI * k / 64));
  const auto edges = Tri(p);
  EXPECT_EQ(edges.size(), 3u * 64 - 3 - 64);
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j)
      ASSERT_FALSE(ProperCross(p, edges[i], edges[j]));
}

}  // namespace
}  // namespace robohop
