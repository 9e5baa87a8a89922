#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace evalrun {

// A rigid transform. Name instances by direction: `cam_from_model` maps model coordinates to
// camera coordinates, x_cam = rotation * x_model + translation. Metres and radians.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Pose() = default;
  Pose(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}

  static Pose Identity() { return Pose(); }
  static Pose FromMatrix(const Eigen::Matrix4d& m) {
    return Pose(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
  }

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  // (a_from_b * b_from_c) is a_from_c.
  Pose operator*(const Pose& other) const {
    return Pose(rotation * other.rotation, rotation * other.translation + translation);
  }
  Pose Inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return Pose(rt, -(rt * translation));
  }
  Eigen::Matrix4d ToMatrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation;
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
  // 16 values, row-major, as view.json and BOP files want them.
  std::array<double, 16> ToRowMajor() const;
};

// Angle of a rotation matrix, radians in [0, pi]. From atan2(sine, cosine) rather than
// acos(cosine): acos loses half the digits near 0, so a pose compared with itself would show
// 1e-6 degrees instead of 0.
double RotationAngle(const Eigen::Matrix3d& rotation);

// Angle of the rotation between two rotation matrices, in radians, in [0, pi].
double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace evalrun
