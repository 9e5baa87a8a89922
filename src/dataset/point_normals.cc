#include "dataset/point_normals.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "util/error.h"

namespace evalrun {
namespace {

// Points bucketed in cubic cells; k-nearest queries search growing shells of cells.
class PointGrid {
 public:
  explicit PointGrid(const std::vector<Eigen::Vector3f>& points) : points_(points) {
    for (const auto& p : points) bounds_.extend(p.cast<double>());
    const Eigen::Vector3d size = bounds_.sizes();
    const double n = static_cast<double>(points.size());
    // About a handful of points per occupied cell for surface samples (volume / n is the cell
    // for solid samples; flat or thin clouds need the area or length based estimates).
    const double sorted[3] = {size.minCoeff(), size.sum() - size.minCoeff() - size.maxCoeff(),
                              size.maxCoeff()};
    cell_ = std::max(
        {std::cbrt(size.prod() / n), std::sqrt(sorted[1] * sorted[2] / n), sorted[2] / n, 1e-9});
    cells_ = ((size / cell_).array().floor() + 1).cast<int>();
    max_ring_ = cells_.maxCoeff();
    std::vector<uint64_t> keys(points.size());
    for (size_t i = 0; i < points.size(); ++i) keys[i] = Key(CellOf(points[i]));
    order_.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) order_[i] = static_cast<int>(i);
    std::sort(order_.begin(), order_.end(), [&](int a, int b) { return keys[a] < keys[b]; });
    for (size_t i = 0; i < order_.size();) {
      size_t j = i;
      while (j < order_.size() && keys[order_[j]] == keys[order_[i]]) ++j;
      ranges_.emplace(keys[order_[i]], std::make_pair(i, j));
      i = j;
    }
  }

  // The k nearest points to points[query] (itself included) as (squared distance, index),
  // nearest first.
  void Nearest(int query, int k, std::vector<std::pair<float, int>>* result) const {
    const Eigen::Vector3f& q = points_[query];
    const Eigen::Vector3i centre = CellOf(q);
    std::priority_queue<std::pair<float, int>> best;  // the worst of the best on top
    auto consider = [&](int index) {
      const float d2 = (points_[index] - q).squaredNorm();
      if (static_cast<int>(best.size()) < k) {
        best.emplace(d2, index);
      } else if (d2 < best.top().first) {
        best.pop();
        best.emplace(d2, index);
      }
    };
    size_t cells_visited = 0;
    for (int ring = 0; ring <= max_ring_; ++ring) {
      // A point far from all others (an outlier of a scan) would search shell after empty
      // shell: once the shells cost more than the points, every point is looked at instead.
      if (cells_visited > points_.size()) {
        best = {};
        for (size_t index = 0; index < points_.size(); ++index) consider(static_cast<int>(index));
        break;
      }
      for (int dx = -ring; dx <= ring; ++dx) {
        for (int dy = -ring; dy <= ring; ++dy) {
          // The shell only: inside it, z takes its two faces (in the same order as before).
          const bool side = std::abs(dx) == ring || std::abs(dy) == ring;
          for (int dz = -ring; dz <= ring; dz += side || ring == 0 ? 1 : 2 * ring) {
            ++cells_visited;
            const Eigen::Vector3i cell = centre + Eigen::Vector3i(dx, dy, dz);
            if ((cell.array() < 0).any() || (cell.array() >= cells_.array()).any()) continue;
            const auto it = ranges_.find(Key(cell));
            if (it == ranges_.end()) continue;
            for (size_t i = it->second.first; i < it->second.second; ++i) consider(order_[i]);
          }
        }
      }
      // Points outside the searched shells are at least ring * cell away.
      const double reach = ring * cell_;
      if (static_cast<int>(best.size()) == k && best.top().first <= reach * reach) break;
    }
    result->clear();
    while (!best.empty()) {
      result->push_back(best.top());
      best.pop();
    }
    std::reverse(result->begin(), result->end());
  }

 private:
  Eigen::Vector3i CellOf(const Eigen::Vector3f& p) const {
    return ClampToGrid(((p.cast<double>() - bounds_.min()) / cell_).array().floor().cast<int>());
  }
  Eigen::Vector3i ClampToGrid(const Eigen::Vector3i& c) const {
    return c.cwiseMax(0).cwiseMin(cells_ - Eigen::Vector3i::Ones());
  }
  uint64_t Key(const Eigen::Vector3i& c) const {
    return (static_cast<uint64_t>(c.z()) * cells_.y() + c.y()) * cells_.x() + c.x();
  }

  const std::vector<Eigen::Vector3f>& points_;
  Eigen::AlignedBox3d bounds_;
  double cell_ = 1;
  Eigen::Vector3i cells_ = Eigen::Vector3i::Ones();
  int max_ring_ = 0;
  std::vector<int> order_;
  std::unordered_map<uint64_t, std::pair<size_t, size_t>> ranges_;
};

}  // namespace

PointNeighbourhoodStats AnalysePointNeighbourhoods(const std::vector<Eigen::Vector3f>& points,
                                                   int neighbours) {
  EVALRUN_CHECK(points.size() >= 3, "normal estimation needs at least 3 points");
  const int k = std::min<int>(neighbours, static_cast<int>(points.size()));
  const PointGrid grid(points);
  PointNeighbourhoodStats stats;
  stats.normals.resize(points.size());
  std::vector<double> spacing(points.size());
  std::vector<std::pair<float, int>> nearest;
  for (size_t i = 0; i < points.size(); ++i) {
    grid.Nearest(static_cast<int>(i), k, &nearest);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& [d2, index] : nearest) mean += points[index].cast<double>();
    mean /= static_cast<double>(nearest.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const auto& [d2, index] : nearest) {
      const Eigen::Vector3d d = points[index].cast<double>() - mean;
      covariance += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    stats.normals[i] = solver.eigenvectors().col(0).normalized().cast<float>();
    spacing[i] = std::sqrt(nearest[std::min<size_t>(4, nearest.size() - 1)].first);
  }
  auto middle = spacing.begin() + spacing.size() / 2;
  std::nth_element(spacing.begin(), middle, spacing.end());
  stats.median_spacing = *middle;
  return stats;
}

}  // namespace evalrun
