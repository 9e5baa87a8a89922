#include "render/vertex_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>
#include <vector>

namespace evalrun {
namespace {

// A grid of n x n quads, two triangles each, counter-clockwise, in shuffled order.
std::vector<uint32_t> ShuffledGrid(int n, size_t* vertex_count) {
  std::vector<std::array<uint32_t, 3>> triangles;
  const auto id = [n](int x, int y) { return static_cast<uint32_t>(y * (n + 1) + x); };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      triangles.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
      triangles.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
    }
  }
  std::mt19937 rng(7);
  std::shuffle(triangles.begin(), triangles.end(), rng);
  std::vector<uint32_t> indices;
  for (const auto& t : triangles) indices.insert(indices.end(), t.begin(), t.end());
  *vertex_count = static_cast<size_t>((n + 1) * (n + 1));
  return indices;
}

// Each triangle rotated so its smallest index comes first (keeps the winding), then sorted.
std::vector<std::array<uint32_t, 3>> Canonical(const std::vector<uint32_t>& indices) {
  std::vector<std::array<uint32_t, 3>> out;
  for (size_t i = 0; i < indices.size(); i += 3) {
    std::array<uint32_t, 3> t{indices[i], indices[i + 1], indices[i + 2]};
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(VertexOrder, ReordersTrianglesKeepingEachOneAndItsWinding) {
  size_t vertex_count = 0;
  const std::vector<uint32_t> indices = ShuffledGrid(60, &vertex_count);
  const std::vector<uint32_t> ordered = OptimizeTriangleOrder(indices, vertex_count);
  ASSERT_EQ(ordered.size(), indices.size());
  EXPECT_EQ(Canonical(ordered), Canonical(indices));
  const double before = AverageCacheMissRatio(indices, vertex_count, 32);
  const double after = AverageCacheMissRatio(ordered, vertex_count, 32);
  EXPECT_GT(before, 2.0);  // shuffled: almost no reuse
  EXPECT_LT(after, 0.8);   // a regular grid can reach ~0.6 with 32 entries
}

TEST(VertexOrder, FirstUseNumberingIsAPermutationInOrderOfUse) {
  const std::vector<uint32_t> indices = {5, 2, 7, 2, 7, 0};
  const std::vector<uint32_t> new_from_old = VertexOrderOfFirstUse(indices, 9);
  ASSERT_EQ(new_from_old.size(), 9u);
  EXPECT_EQ(new_from_old[5], 0u);
  EXPECT_EQ(new_from_old[2], 1u);
  EXPECT_EQ(new_from_old[7], 2u);
  EXPECT_EQ(new_from_old[0], 3u);
  std::vector<uint32_t> sorted = new_from_old;
  std::sort(sorted.begin(), sorted.end());
  std::vector<uint32_t> identity(9);
  std::iota(identity.begin(), identity.end(), 0u);
  EXPECT_EQ(sorted, identity);  // unused vertices 1, 3, 4, 6, 8 come last
}

TEST(VertexOrder, HandlesEmptyAndDegenerateInput) {
  EXPECT_TRUE(OptimizeTriangleOrder({}, 0).empty());
  EXPECT_EQ(AverageCacheMissRatio({}, 0, 32), 0.0);
  const std::vector<uint32_t> degenerate = {0, 0, 1, 1, 2, 3};
  EXPECT_EQ(Canonical(OptimizeTriangleOrder(degenerate, 4)), Canonical(degenerate));
  EXPECT_THROW(OptimizeTriangleOrder({0, 1, 5}, 3), std::logic_error);
}

}  // namespace
}  // namespace evalrun
