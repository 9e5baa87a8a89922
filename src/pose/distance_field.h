#pragma once

// Unsigned distance to an object's surface on a regular grid, for measurement models that
// evaluate millions of point-to-surface distances per pose search (Scaling Series: thousands
// of particles x a hundred points x tens of iterations). A k-d tree query costs about a
// microsecond; a trilinear lookup here a few tens of nanoseconds.

#include <vector>

#include <Eigen/Core>

#include "pose/pose_model.h"

namespace evalrun {

class DistanceField {
 public:
  // The grid covers the model's bounding box grown by `margin` (metres) on every side, with
  // cubic cells of `cell` metres; each node holds the exact distance from its position to the
  // nearest of `model`'s surface points (PoseModel's area-uniform sample, so the value is the
  // surface distance up to the sample spacing). `threads` as in ParallelFor. An empty model
  // gives a field that is +infinity everywhere.
  DistanceField(const PoseModel& model, double cell, double margin, int threads = 0);

  // Distance from `model_point` (model frame, metres) to the surface, trilinearly
  // interpolated between nodes (exact at nodes; the interpolation error is below half a cell
  // and vanishes away from the surface, where the distance is nearly linear). Outside the
  // grid: the value at the nearest grid point plus the distance to the grid, a close upper
  // estimate that keeps the function continuous. A non-finite point is infinitely far.
  float Distance(const Eigen::Vector3f& model_point) const;

  double cell() const { return cell_; }
  const Eigen::Vector3f& origin() const { return origin_; }  // the node (0, 0, 0)
  const Eigen::Vector3i& size() const { return size_; }      // nodes along x, y, z
  // Centre, extent (per axis) and half diagonal of the bounding box of the model's points.
  const Eigen::Vector3f& centre() const { return centre_; }
  const Eigen::Vector3f& extent() const { return extent_; }
  float radius() const { return radius_; }

 private:
  float Node(int x, int y, int z) const {
    return values_[(static_cast<size_t>(z) * size_.y() + y) * size_.x() + x];
  }

  double cell_ = 0;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();
  Eigen::Vector3f centre_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f extent_ = Eigen::Vector3f::Zero();
  float radius_ = 0;
  std::vector<float> values_;  // x fastest
};

}  // namespace evalrun
