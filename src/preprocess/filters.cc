#include "preprocess/filters.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "preprocess/disjoint_sets.h"
#include "preprocess/neighbour_grid.h"
#include "util/error.h"

namespace evalrun {
namespace {

using preprocess_internal::Neighbour;
using preprocess_internal::NeighbourGrid;

std::vector<uint32_t> AllIndices(size_t n) {
  std::vector<uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  return all;
}

void CheckFinite(const std::vector<Eigen::Vector3f>& points) {
  for (const Eigen::Vector3f& p : points)
    EVALRUN_CHECK(p.allFinite(), "filters need finite points");
}

}  // namespace

PointSet SelectPoints(const PointSet& points, const std::vector<uint32_t>& indices) {
  PointSet out;
  out.viewpoint = points.viewpoint;
  const bool rgb = points.rgb.size() == points.size();
  const bool normals = points.has_normals();
  out.xyz.reserve(indices.size());
  if (rgb) out.rgb.reserve(indices.size());
  if (normals) out.normals.reserve(indices.size());
  for (uint32_t i : indices) {
    EVALRUN_CHECK(i < points.size(), "point index out of range");
    out.xyz.push_back(points.xyz[i]);
    if (rgb) out.rgb.push_back(points.rgb[i]);
    if (normals) out.normals.push_back(points.normals[i]);
  }
  return out;
}

std::vector<uint32_t> StatisticalInliers(const std::vector<Eigen::Vector3f>& points,
                                         const OutlierOptions& options) {
  const size_t k = static_cast<size_t>(options.mean_k);
  if (points.size() <= k) return AllIndices(points.size());
  CheckFinite(points);
  // PCL's StatisticalOutlierRemoval, computed the same way: the mean distance to the k
  // nearest other points, then mean + multiplier * sample standard deviation over points.
  const NeighbourGrid grid(points, NeighbourGrid::CellSizeForKnn(points, options.mean_k + 1));
  std::vector<double> mean_distance(points.size());
  std::vector<Neighbour> nearest;
  for (size_t i = 0; i < points.size(); ++i) {
    grid.Nearest(points[i], k + 1, &nearest);
    double sum = 0;
    for (size_t j = 1; j < nearest.size(); ++j) sum += std::sqrt(nearest[j].squared_distance);
    mean_distance[i] = sum / static_cast<double>(k);
  }
  double sum = 0, sum_sq = 0;
  for (double d : mean_distance) {
    sum += d;
    sum_sq += d * d;
  }
  const double n = static_cast<double>(points.size());
  const double mean = sum / n;
  const double variance = std::max(0.0, (sum_sq - sum * sum / n) / (n - 1));
  const double threshold = mean + options.stddev_multiplier * std::sqrt(variance);
  std::vector<uint32_t> kept;
  kept.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (mean_distance[i] <= threshold) kept.push_back(static_cast<uint32_t>(i));
  }
  return kept;
}

PointSet RemoveStatisticalOutliers(const PointSet& points, const OutlierOptions& options) {
  return SelectPoints(points, StatisticalInliers(points.xyz, options));
}

std::vector<std::vector<uint32_t>> EuclideanClusters(const std::vector<Eigen::Vector3f>& points,
                                                     double tolerance) {
  std::vector<std::vector<uint32_t>> clusters;
  if (points.empty()) return clusters;
  CheckFinite(points);
  const float radius = static_cast<float>(tolerance);
  const NeighbourGrid grid(points, radius);
  DisjointSets sets(points.size());
  for (uint32_t i = 0; i < points.size(); ++i) {
    grid.ForEachWithin(points[i], radius, [&](uint32_t j, float) {
      if (j > i) sets.Union(i, j);
    });
  }
  // Members in ascending order, clusters largest first, ties by their first point.
  std::vector<int32_t> cluster_of_root(points.size(), -1);
  for (uint32_t i = 0; i < points.size(); ++i) {
    const uint32_t root = sets.Find(i);
    if (cluster_of_root[root] < 0) {
      cluster_of_root[root] = static_cast<int32_t>(clusters.size());
      clusters.emplace_back();
    }
    clusters[cluster_of_root[root]].push_back(i);
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

std::vector<uint32_t> ClusterFilterInliers(const std::vector<Eigen::Vector3f>& points,
                                           const ClusterFilterOptions& options) {
  std::vector<uint32_t> kept;
  for (const std::vector<uint32_t>& cluster : EuclideanClusters(points, options.tolerance)) {
    if (cluster.size() < static_cast<size_t>(options.min_points)) continue;
    Eigen::AlignedBox3f box;
    for (uint32_t i : cluster) box.extend(points[i]);
    if (box.diagonal().norm() < options.min_extent) continue;
    kept.insert(kept.end(), cluster.begin(), cluster.end());
    if (options.keep_largest_only) break;  // clusters come largest first
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

PointSet RemoveSmallClusters(const PointSet& points, const ClusterFilterOptions& options) {
  return SelectPoints(points, ClusterFilterInliers(points.xyz, options));
}

PointSet VoxelDownsample(const PointSet& points, const VoxelOptions& options) {
  PointSet out;
  out.viewpoint = points.viewpoint;
  if (points.empty()) return out;
  const double inv_leaf = 1.0 / options.leaf_size;
  struct Keyed {
    std::array<int64_t, 3> key;  // z, y, x voxel index
    uint32_t index;
  };
  std::vector<Keyed> keyed(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points.xyz[i];
    EVALRUN_CHECK(p.allFinite(), "VoxelDownsample needs finite points");
    keyed[i] = {{static_cast<int64_t>(std::floor(p.z() * inv_leaf)),
                 static_cast<int64_t>(std::floor(p.y() * inv_leaf)),
                 static_cast<int64_t>(std::floor(p.x() * inv_leaf))},
                static_cast<uint32_t>(i)};
  }
  // Stable by input index within a voxel, so the "first point" of a voxel is well defined.
  std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
    return a.key != b.key ? a.key < b.key : a.index < b.index;
  });
  const bool rgb = points.rgb.size() == points.size();
  const bool normals = points.has_normals();
  for (size_t begin = 0; begin < keyed.size();) {
    size_t end = begin + 1;
    while (end < keyed.size() && keyed[end].key == keyed[begin].key) ++end;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    std::array<uint32_t, 3> colour{0, 0, 0};
    for (size_t k = begin; k < end; ++k) {
      const uint32_t i = keyed[k].index;
      sum += points.xyz[i].cast<double>();
      if (rgb) {
        for (int c = 0; c < 3; ++c) colour[c] += points.rgb[i][c];
      }
      if (normals) normal += points.normals[i].cast<double>();
    }
    const double count = static_cast<double>(end - begin);
    out.xyz.push_back((sum / count).cast<float>());
    if (rgb) {
      Rgb8 mean;
      for (int c = 0; c < 3; ++c) mean[c] = static_cast<uint8_t>(std::lround(colour[c] / count));
      out.rgb.push_back(mean);
    }
    if (normals) {
      const double norm = normal.norm();
      out.normals.push_back(norm > 1e-6 ? Eigen::Vector3f((normal / norm).cast<float>())
                                        : points.normals[keyed[begin].index]);
    }
    begin = end;
  }
  return out;
}

}  // namespace evalrun
