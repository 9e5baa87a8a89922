#pragma once

#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"

namespace evalrun {

// An unorganized coloured point set with normals: a segmented object cluster, in the frame of
// the camera that saw it (metres). The arrays have one entry per point; `normals` is empty
// until estimated, then unit length and oriented towards `viewpoint`.
struct PointSet {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<Rgb8> rgb;
  std::vector<Eigen::Vector3f> normals;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // the camera centre in this frame

  size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  bool has_normals() const { return !xyz.empty() && normals.size() == xyz.size(); }
};

}  // namespace evalrun
