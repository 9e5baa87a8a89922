#pragma once

// Neighbour search on a uniform grid of cubic cells (src/preprocess, and GRSD2's normals and
// RSD in src/descriptors). PCL's kd-tree (FLANN) enters an OpenMP parallel region per query, which
// costs a futex system call each time: ~5 us per query on these VMs, 10-15 ms per 2k-point view for
// outlier removal, normals or clustering. A grid answers the same queries exactly, in ~0.3 us,
// deterministically.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace evalrun::preprocess_internal {

struct Neighbour {
  float squared_distance;
  uint32_t index;
  bool operator<(const Neighbour& o) const {
    return squared_distance != o.squared_distance ? squared_distance < o.squared_distance
                                                  : index < o.index;
  }
};

class NeighbourGrid {
 public:
  // Buckets the (finite) points in cells of side `cell_size`; keeps a pointer to them, so
  // they must outlive the grid and stay unchanged.
  NeighbourGrid(const std::vector<Eigen::Vector3f>& points, float cell_size);

  // A cell size for k-nearest queries on points sampled from a surface: about k points per
  // cell, from the point count and the two largest bounding-box extents.
  static float CellSizeForKnn(const std::vector<Eigen::Vector3f>& points, int k);

  // Calls f(index, squared_distance) for every point within `radius` of q (q itself too when
  // it is one of the points), in grid order.
  template <typename F>
  void ForEachWithin(const Eigen::Vector3f& q, float radius, F&& f) const {
    if (points_->empty()) return;
    const float r2 = radius * radius;
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, CellCoord(q[a] - radius, a));
      hi[a] = std::min(dims_[a] - 1, CellCoord(q[a] + radius, a));
      if (lo[a] > hi[a]) return;
    }
    for (int z = lo[2]; z <= hi[2]; ++z) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        const auto [begin, end] = Run(lo[0], hi[0], y, z);
        for (uint32_t k = begin; k < end; ++k) {
          const uint32_t i = order_[k];
          const float d2 = ((*points_)[i] - q).squaredNorm();
          if (d2 <= r2) f(i, d2);
        }
      }
    }
  }

  // The k nearest points to q, nearest first (ties by index); fewer when there are fewer
  // points. q itself is included when it is one of the points.
  void Nearest(const Eigen::Vector3f& q, size_t k, std::vector<Neighbour>* out) const;

 private:
  struct Cell {
    uint64_t key;
    uint32_t begin, end;  // range in order_
  };
  int CellCoord(float v, int axis) const {
    const float c = std::floor((v - origin_[axis]) * inv_cell_);
    // Clamped to int range; callers clamp to the grid.
    return static_cast<int>(std::clamp(c, -1.0f, static_cast<float>(dims_[axis])));
  }
  static uint64_t Key(int x, int y, int z) {
    return (static_cast<uint64_t>(z) << 42) | (static_cast<uint64_t>(y) << 21) |
           static_cast<uint64_t>(x);
  }
  // The points of cells x0..x1 of row (y, z), all inside the grid: a range of order_, since
  // the points are sorted by (z, y, x) cell.
  std::pair<uint32_t, uint32_t> Run(int x0, int x1, int y, int z) const {
    if (!start_.empty()) {
      const size_t row = (static_cast<size_t>(z) * dims_[1] + y) * dims_[0];
      return {start_[row + x0], start_[row + x1 + 1]};
    }
    uint32_t begin = 0, end = 0;
    bool found = false;
    for (int x = x0; x <= x1; ++x) {
      const Cell* cell = Find(x, y, z);
      if (cell == nullptr) continue;
      if (!found) begin = cell->begin;
      found = true;
      end = cell->end;
    }
    return {begin, end};
  }
  const Cell* Find(int x, int y, int z) const;

  const std::vector<Eigen::Vector3f>* points_;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float cell_ = 1, inv_cell_ = 1;
  int dims_[3] = {0, 0, 0};
  std::vector<uint32_t> order_;  // point indices sorted by cell
  // Dense grids (few cells): start_[c] is the first position in order_ of a point in cell c
  // or later, cells numbered (z * dims_y + y) * dims_x + x. Sparse grids: a hash of cells.
  std::vector<uint32_t> start_;
  std::vector<Cell> cells_;
  std::vector<int32_t> slots_;  // open-addressing hash: index into cells_, -1 empty
  uint64_t slot_mask_ = 0;
};

}  // namespace evalrun::preprocess_internal
