#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace evalrun {

// Union-find with path halving, for clustering. The root of a set is its smallest index, so
// cluster labels do not depend on the order the unions happen in.
struct DisjointSets {
  std::vector<uint32_t> parent;

  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t Find(uint32_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }
  void Union(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace evalrun
