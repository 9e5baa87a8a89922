#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "config/check.h"
#include "preprocess/point_set.h"

namespace evalrun {

// Filters on unorganized points. Each keeps the order of the points it keeps, and each has an
// index form (which points survive) so an organized cloud can be filtered through its mask.
// All are deterministic and re-entrant.

// Statistical outlier removal (PCL StatisticalOutlierRemoval): a point whose mean distance to
// its `mean_k` nearest neighbours exceeds the mean of that quantity over all points by more
// than `stddev_multiplier` standard deviations is dropped (flying pixels, speckle). The
// distances of a depth view have a long tail at grazing angles, so 3 rather than PCL's usual
// 1-2: with 2, about 4 % of a clean rendered object (its silhouette) would go.
struct OutlierOptions {
  bool enabled = false;
  int mean_k = 20;
  double stddev_multiplier = 3.0;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "drop statistical outliers before normals are estimated");
    v("mean_k", mean_k, "neighbours whose mean distance is compared");
    v("stddev_multiplier", stddev_multiplier,
      "drop points beyond mean + this many standard deviations of the mean distance");
  }
  void Check() const {
    CheckRange("mean_k", mean_k, 1, 1000);
    CheckRange("stddev_multiplier", stddev_multiplier, 0, 100);
  }
};

// Indices (ascending) of the points that are not outliers; all of them when there are no
// more than mean_k points (too few to estimate the statistics).
std::vector<uint32_t> StatisticalInliers(const std::vector<Eigen::Vector3f>& points,
                                         const OutlierOptions& options);
PointSet RemoveStatisticalOutliers(const PointSet& points, const OutlierOptions& options);

// Euclidean clustering (points closer than `tolerance` are linked, PCL
// EuclideanClusterExtraction) and rejection of small clusters: the large-object paper ignores
// clusters "interpreted as small ... (minimal volume, size of the bounding box)". A cluster
// survives with at least `min_points` points and a bounding-box diagonal of at least
// `min_extent` metres; with keep_largest_only only the largest surviving cluster stays.
struct ClusterFilterOptions {
  bool enabled = false;
  double tolerance = 0.01;
  int min_points = 50;
  double min_extent = 0.0;
  bool keep_largest_only = false;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "drop small clusters (specks the segmentation left)");
    v("tolerance", tolerance, "points closer than this are in one cluster, metres");
    v("min_points", min_points, "clusters with fewer points are dropped");
    v("min_extent", min_extent, "clusters whose bounding-box diagonal is shorter are dropped, m");
    v("keep_largest_only", keep_largest_only, "keep only the largest cluster that survives");
  }
  void Check() const {
    CheckPositive("tolerance", tolerance);
    CheckRange("min_points", min_points, 1, 1e9);
    CheckRange("min_extent", min_extent, 0, 1e3);
  }
};

// Clusters as lists of ascending point indices, largest first (ties: lowest first index).
std::vector<std::vector<uint32_t>> EuclideanClusters(const std::vector<Eigen::Vector3f>& points,
                                                     double tolerance);
// Indices (ascending) of the points in surviving clusters.
std::vector<uint32_t> ClusterFilterInliers(const std::vector<Eigen::Vector3f>& points,
                                           const ClusterFilterOptions& options);
PointSet RemoveSmallClusters(const PointSet& points, const ClusterFilterOptions& options);

// Voxel-grid down-sampling: one point per occupied cube of side `leaf_size` (cubes aligned to
// the frame origin), at the mean of its points, with their mean colour (rounded) and, when the
// input has normals, their mean normal re-normalised (the first point's where they cancel).
// Output in voxel order (z, then y, then x index), so it does not depend on the input order.
struct VoxelOptions {
  bool enabled = false;
  double leaf_size = 0.005;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "down-sample to one point per voxel (last step)");
    v("leaf_size", leaf_size, "voxel side, metres");
  }
  void Check() const { CheckRange("leaf_size", leaf_size, 1e-5, 10); }
};

PointSet VoxelDownsample(const PointSet& points, const VoxelOptions& options);

// The points at `indices`, with their colours and normals where present.
PointSet SelectPoints(const PointSet& points, const std::vector<uint32_t>& indices);

}  // namespace evalrun
