#include "geometry/pose.h"

#include <cmath>

namespace evalrun {

std::array<double, 16> Pose::ToRowMajor() const {
  const Eigen::Matrix4d m = ToMatrix();
  std::array<double, 16> values{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) values[4 * r + c] = m(r, c);
  return values;
}

double RotationAngle(const Eigen::Matrix3d& rotation) {
  // For R = Rot(u, a): R - R^T = 2 sin(a) [u]x and trace(R) = 1 + 2 cos(a).
  const Eigen::Vector3d twice_sine_axis(rotation(2, 1) - rotation(1, 2),
                                        rotation(0, 2) - rotation(2, 0),
                                        rotation(1, 0) - rotation(0, 1));
  return std::atan2(0.5 * twice_sine_axis.norm(), 0.5 * (rotation.trace() - 1.0));
}

double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationAngle(a.transpose() * b);
}

}  // namespace evalrun
