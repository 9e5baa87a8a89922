#include "pose/distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"
#include "util/parallel.h"

namespace evalrun {

DistanceField::DistanceField(const PoseModel& model, double cell, double margin, int threads)
    : cell_(cell) {
  EVALRUN_CHECK(cell > 0 && margin >= 0, "distance field: cell must be > 0 and margin >= 0");
  if (model.empty()) {
    size_ = Eigen::Vector3i::Ones();
    values_.assign(1, std::numeric_limits<float>::infinity());
    return;
  }
  Eigen::Vector3f lo = model.points().front(), hi = lo;
  for (const Eigen::Vector3f& p : model.points()) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  centre_ = 0.5f * (lo + hi);
  extent_ = hi - lo;
  radius_ = 0.5f * (hi - lo).norm();
  const Eigen::Vector3f grown_lo = lo - Eigen::Vector3f::Constant(static_cast<float>(margin));
  const Eigen::Vector3f extent =
      (hi - lo) + Eigen::Vector3f::Constant(2 * static_cast<float>(margin));
  origin_ = grown_lo;
  for (int a = 0; a < 3; ++a)
    size_[a] = std::max(2, static_cast<int>(std::ceil(extent[a] / cell)) + 1);
  values_.resize(static_cast<size_t>(size_.x()) * size_.y() * size_.z());

  // One row of nodes along x per task. Neighbouring nodes are `cell` apart, so the previous
  // node's distance plus one cell bounds the next one's: the bound prunes the tree search to a
  // small neighbourhood of the answer, and the result stays exact (up to float rounding).
  const size_t rows = static_cast<size_t>(size_.y()) * size_.z();
  ParallelFor(rows, threads, [&](size_t row, int) {
    const int y = static_cast<int>(row % size_.y());
    const int z = static_cast<int>(row / size_.y());
    float* out = &values_[row * size_.x()];
    double bound_sq = std::numeric_limits<double>::infinity();
    for (int x = 0; x < size_.x(); ++x) {
      const Eigen::Vector3d node =
          (origin_ + cell_ * Eigen::Vector3f(x, y, z).cast<float>()).cast<double>();
      const double d_sq = model.index().NearestSquaredDistance(node, bound_sq);
      const double d = std::sqrt(d_sq);
      out[x] = static_cast<float>(d);
      bound_sq = (d + cell_) * (d + cell_) * (1 + 1e-9);
    }
  });
}

float DistanceField::Distance(const Eigen::Vector3f& model_point) const {
  if (values_.size() == 1) return values_[0];  // the empty model's field
  const Eigen::Vector3f grid = (model_point - origin_) / static_cast<float>(cell_);
  float outside = 0;  // distance from the point to the grid's box, metres
  Eigen::Vector3f clamped = grid;
  for (int a = 0; a < 3; ++a) {
    const float top = static_cast<float>(size_[a] - 1);
    if (!(grid[a] >= 0)) {  // below the grid, or NaN (infinitely far; off the fast path)
      outside += grid[a] < 0 ? grid[a] * grid[a] : std::numeric_limits<float>::infinity();
      clamped[a] = 0;
    } else if (grid[a] > top) {
      outside += (grid[a] - top) * (grid[a] - top);
      clamped[a] = top;
    }
  }
  int i[3];
  float f[3];
  for (int a = 0; a < 3; ++a) {
    i[a] = std::min(static_cast<int>(clamped[a]), size_[a] - 2);
    f[a] = clamped[a] - static_cast<float>(i[a]);
  }
  const int x = i[0], y = i[1], z = i[2];
  const float c00 = Node(x, y, z) + f[0] * (Node(x + 1, y, z) - Node(x, y, z));
  const float c10 = Node(x, y + 1, z) + f[0] * (Node(x + 1, y + 1, z) - Node(x, y + 1, z));
  const float c01 = Node(x, y, z + 1) + f[0] * (Node(x + 1, y, z + 1) - Node(x, y, z + 1));
  const float c11 =
      Node(x, y + 1, z + 1) + f[0] * (Node(x + 1, y + 1, z + 1) - Node(x, y + 1, z + 1));
  const float c0 = c00 + f[1] * (c10 - c00);
  const float c1 = c01 + f[1] * (c11 - c01);
  const float inside = c0 + f[2] * (c1 - c0);
  return outside > 0 ? inside + std::sqrt(outside) * static_cast<float>(cell_) : inside;
}

}  // namespace evalrun
