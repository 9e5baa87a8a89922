#include "geometry/pose.h"

#include <algorithm>
#include <cmath>

namespace evalrun {

std::array<double, 16> Pose::ToRowMajor() const {
  const Eigen::Matrix4d m = ToMatrix();
  std::array<double, 16> values{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) values[4 * r + c] = m(r, c);
  return values;
}

double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double cos_angle = ((a.transpose() * b).trace() - 1.0) / 2.0;
  return std::acos(std::clamp(cos_angle, -1.0, 1.0));
}

}  // namespace evalrun
