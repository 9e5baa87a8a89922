#pragma once

#include <vector>

#include <Eigen/Core>

namespace evalrun {

struct PointNeighbourhoodStats {
  std::vector<Eigen::Vector3f> normals;  // unit; the sign is arbitrary, callers orient them
  // Median over points of the distance to the 4th nearest other point: a robust point spacing.
  double median_spacing = 0;
};

// Normals by PCA over each point's `neighbours` nearest points (itself included): the direction
// of least spread. Nearest neighbours come from a uniform grid, so this needs no PCL features
// or kd-tree library. Needs at least 3 points (checked).
PointNeighbourhoodStats AnalysePointNeighbourhoods(const std::vector<Eigen::Vector3f>& points,
                                                   int neighbours);

}  // namespace evalrun
