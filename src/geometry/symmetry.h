#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace evalrun {

// An object's symmetries in its model frame, the notion of BOP's models_info.json:
// kNone; kContinuous: every turn about `axis` through `origin` (a cone), each also composed
// with every listed `rotation` (a cylinder: the half turn that flips it end over end), as BOP
// lists symmetries_discrete beside symmetries_continuous; kSphere: every rotation about
// `origin`; kDiscrete: a finite list of rotations that map the object onto itself (identity is
// implied and not listed). Metrics must combine the continuous part with `rotations`.
struct Symmetry {
  enum class Kind { kNone, kContinuous, kDiscrete, kSphere };
  Kind kind = Kind::kNone;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, for kContinuous
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix3d> rotations;  // kDiscrete, and the extra flips of kContinuous

  static Symmetry None() { return {}; }
  static Symmetry Continuous(const Eigen::Vector3d& axis);
  static Symmetry Sphere();
  // The 180-degree turns about the given axes, and their products (a box: x, y, z). Throws
  // std::invalid_argument when they do not form a finite group (of at most 360 rotations).
  static Symmetry HalfTurnsAbout(const std::vector<Eigen::Vector3d>& axes);
  // All 24 rotations of the cube's rotation group except identity.
  static Symmetry Cube();
  // n-fold rotations about an axis (n-1 listed rotations).
  static Symmetry NFold(const Eigen::Vector3d& axis, int n);
};

std::string ToString(Symmetry::Kind kind);

}  // namespace evalrun
