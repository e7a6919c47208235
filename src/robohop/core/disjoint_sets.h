// Union-find over caller-owned arrays (so a hot loop can reuse them):
// union by size, path halving. `parent` must start as 0, 1, ..., n-1 and
// `size` as all 1 (Reset does both).
#pragma once

#include <numeric>
#include <utility>
#include <vector>

namespace robohop {

struct DisjointSets {
  std::vector<int>& parent;
  std::vector<int>& size;

  void Reset(int n) {
    parent.resize(static_cast<std::size_t>(n));
    std::iota(parent.begin(), parent.end(), 0);
    size.assign(static_cast<std::size_t>(n), 1);
  }
  int Find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  int Join(int a, int b) {  // roots a != b; returns the new root
    if (size[a] < size[b]) std::swap(a, b);
    parent[b] = a;
    size[a] += size[b];
    return a;
  }
};

}  // namespace robohop
