#include "metrics/pose_error.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "geometry/angles.h"
#include "util/error.h"

namespace evalrun {
namespace {

// Identity first, then the listed rotations: the discrete group, or the flips of kContinuous.
std::vector<Eigen::Matrix3d> WithIdentity(const std::vector<Eigen::Matrix3d>& rotations) {
  std::vector<Eigen::Matrix3d> all{Eigen::Matrix3d::Identity()};
  all.insert(all.end(), rotations.begin(), rotations.end());
  return all;
}

}  // namespace

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double RotationErrorDeg(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                        const Symmetry& symmetry) {
  const Eigen::Matrix3d& r_est = est_cam_from_model.rotation;
  const Eigen::Matrix3d& r_gt = gt_cam_from_model.rotation;
  double best = std::numeric_limits<double>::infinity();
  switch (symmetry.kind) {
    case Symmetry::Kind::kNone:
      best = RotationAngle(r_est.transpose() * r_gt);
      break;
    case Symmetry::Kind::kSphere:
      best = 0.0;
      break;
    case Symmetry::Kind::kDiscrete:
      for (const Eigen::Matrix3d& s : WithIdentity(symmetry.rotations))
        best = std::min(best, RotationAngle(r_est.transpose() * r_gt * s));
      break;
    case Symmetry::Kind::kContinuous: {
      EVALRUN_CHECK(symmetry.axis.norm() > 0, "continuous symmetry without an axis");
      const Eigen::Vector3d axis = symmetry.axis.normalized();
      const Eigen::Vector3d gt_axis = r_gt * axis;
      for (const Eigen::Matrix3d& flip : WithIdentity(symmetry.rotations))
        best = std::min(best, AngleBetween(r_est * (flip.transpose() * axis), gt_axis));
      break;
    }
  }
  return RadToDeg(best);
}

double TranslationErrorMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                          const Symmetry& symmetry) {
  if (symmetry.kind == Symmetry::Kind::kNone)
    return 1000.0 * (est_cam_from_model.translation - gt_cam_from_model.translation).norm();
  const Eigen::Vector3d& o = symmetry.origin;
  return 1000.0 * (est_cam_from_model * o - gt_cam_from_model * o).norm();
}

double YawErrorDeg(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                   const Symmetry& symmetry) {
  if (symmetry.kind == Symmetry::Kind::kSphere) return 0.0;
  if (symmetry.kind == Symmetry::Kind::kContinuous &&
      std::abs(symmetry.axis.normalized().z()) > 1 - 1e-9)
    return 0.0;
  const Eigen::Matrix3d relative =
      gt_cam_from_model.rotation.transpose() * est_cam_from_model.rotation;
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Matrix3d& s : WithIdentity(symmetry.rotations)) {
    // Twist about z of a unit quaternion (w, x, y, z): 2 atan2(z, w).
    const Eigen::Quaterniond q(s.transpose() * relative);
    // w^2 + z^2 = cos^2(swing / 2): past a 90-degree swing of the vertical (the object on its
    // side or upside down) the twist is ill-conditioned, and no yaw makes the pose right.
    if (q.w() * q.w() + q.z() * q.z() < 0.5) {
      best = std::min(best, M_PI);
      continue;
    }
    double twist = std::abs(2 * std::atan2(q.z(), q.w()));
    if (twist > M_PI) twist = 2 * M_PI - twist;
    best = std::min(best, twist);
  }
  return RadToDeg(best);
}

std::vector<Pose> SymmetryTransforms(const Symmetry& symmetry, double max_step_rad) {
  EVALRUN_CHECK(symmetry.kind != Symmetry::Kind::kSphere,
                "a spherical symmetry has no finite set of transforms");
  std::vector<Eigen::Matrix3d> rotations;
  if (symmetry.kind == Symmetry::Kind::kDiscrete) {
    rotations = WithIdentity(symmetry.rotations);
  } else if (symmetry.kind == Symmetry::Kind::kContinuous) {
    EVALRUN_CHECK(max_step_rad > 0, "the sampling step of a continuous symmetry must be > 0");
    const int steps = static_cast<int>(std::ceil(2.0 * M_PI / max_step_rad - 1e-9));
    const Eigen::Vector3d axis = symmetry.axis.normalized();
    for (const Eigen::Matrix3d& flip : WithIdentity(symmetry.rotations))
      for (int i = 0; i < steps; ++i)
        rotations.push_back(Eigen::AngleAxisd(2.0 * M_PI * i / steps, axis).toRotationMatrix() *
                            flip);
  } else {
    rotations.push_back(Eigen::Matrix3d::Identity());
  }
  std::vector<Pose> transforms;
  transforms.reserve(rotations.size());
  for (const Eigen::Matrix3d& s : rotations)
    transforms.emplace_back(s, symmetry.origin - s * symmetry.origin);
  return transforms;
}

}  // namespace evalrun
