#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "preprocess/point_set.h"

namespace evalrun {

// Moving-least-squares up-sampling of sparse clusters (PCL MovingLeastSquares). The
// large-object paper (OUR-CVFH on far segments) up-samples "only clusters of far away objects"
// before describing them, because a far view is much sparser than the model views it is matched
// against; the price is time, which is why the pipeline reports it per view.
//
// A local polynomial of `polynomial_order` is fitted around each point over `search_radius`;
// new points are placed on it:
//   sample_local_plane   a grid of spacing `step_size` within `upsampling_radius` of each
//                        point, projected onto the polynomial;
//   voxel_grid_dilation  the occupied voxels of side `dilation_voxel_size` are dilated
//                        `dilation_iterations` times and every voxel centre is projected.
// Both are deterministic (PCL's random_uniform_density seeds from std::random_device, so it is
// not offered). Colours come from the input point each new point was generated from; normals
// from the fitted surface, oriented towards the viewpoint.
struct MlsOptions {
  enum class Method { kSampleLocalPlane, kVoxelGridDilation };

  bool enabled = false;
  // Only clusters whose median nearest-neighbour spacing exceeds this are up-sampled (0:
  // every cluster). 4 mm is the pixel footprint of a 525 px camera at 2.1 m.
  double min_spacing = 0.004;
  double search_radius = 0.03;
  int polynomial_order = 2;
  Method method = Method::kSampleLocalPlane;
  double upsampling_radius = 0.005;
  double step_size = 0.0025;
  double dilation_voxel_size = 0.002;
  int dilation_iterations = 1;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "up-sample sparse clusters with moving least squares");
    v("min_spacing", min_spacing,
      "up-sample only when the median point spacing exceeds this, metres (0: always)");
    v("search_radius", search_radius, "radius of the local polynomial fit, metres");
    v("polynomial_order", polynomial_order, "order of the local polynomial (1: plane)");
    v("method", method, "where new points go",
      {{"sample_local_plane", Method::kSampleLocalPlane},
       {"voxel_grid_dilation", Method::kVoxelGridDilation}});
    v("upsampling_radius", upsampling_radius,
      "sample_local_plane: radius of the sample disc around each point, metres");
    v("step_size", step_size, "sample_local_plane: spacing of the sample grid, metres");
    v("dilation_voxel_size", dilation_voxel_size, "voxel_grid_dilation: voxel side, metres");
    v("dilation_iterations", dilation_iterations, "voxel_grid_dilation: dilation steps");
  }
  void Check() const {
    CheckRange("min_spacing", min_spacing, 0, 10);
    CheckPositive("search_radius", search_radius);
    CheckRange("polynomial_order", polynomial_order, 1, 5);
    CheckPositive("upsampling_radius", upsampling_radius);
    CheckPositive("step_size", step_size);
    // Bounds the output: about (2 radius / step)^2 points per input point.
    if (upsampling_radius / step_size > 50) {
      throw OptionError("step_size", "expected step_size >= upsampling_radius / 50");
    }
    CheckPositive("dilation_voxel_size", dilation_voxel_size);
    CheckRange("dilation_iterations", dilation_iterations, 0, 20);
  }
};

struct MlsStats {
  bool applied = false;       // false: disabled, or the cluster was dense enough
  double spacing_before = 0;  // median nearest-neighbour distance, metres
  size_t input_points = 0;
  size_t output_points = 0;
};

// Median over points of the distance to the nearest other point (0 for fewer than 2 points).
double MedianPointSpacing(const std::vector<Eigen::Vector3f>& points);

// The up-sampled points with normals, or the input unchanged when MLS is disabled or the
// cluster is not sparse (see min_spacing). Points the fit could not place are dropped.
PointSet UpsampleMls(const PointSet& points, const MlsOptions& options, MlsStats* stats = nullptr);

}  // namespace evalrun
