#include "geometry/symmetry.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace evalrun {
namespace {

void AddIfNew(std::vector<Eigen::Matrix3d>* rotations, const Eigen::Matrix3d& r) {
  if ((r - Eigen::Matrix3d::Identity()).norm() < 1e-9) return;
  for (const auto& existing : *rotations)
    if ((existing - r).norm() < 1e-9) return;
  rotations->push_back(r);
}

// Closes a set of generators under multiplication. Finite rotation groups of objects are
// small (a cube's has 24 elements; half turns about axes 180/n degrees apart give 2n); axes at
// any other angle generate an infinite group, so the closure stops at this size.
constexpr size_t kMaxGroupSize = 360;

std::vector<Eigen::Matrix3d> GroupFrom(const std::vector<Eigen::Matrix3d>& generators) {
  std::vector<Eigen::Matrix3d> group{Eigen::Matrix3d::Identity()};
  bool grew = true;
  auto contains = [&group](const Eigen::Matrix3d& r) {
    for (const auto& g : group)
      if ((g - r).norm() < 1e-9) return true;
    return false;
  };
  while (grew) {
    grew = false;
    const auto current = group;
    for (const auto& a : current)
      for (const auto& b : generators) {
        Eigen::Matrix3d product = a * b;
        if (!contains(product)) {
          group.push_back(product);
          grew = true;
          if (group.size() > kMaxGroupSize)
            throw std::invalid_argument(
                "expected rotations that form a finite group of at most 360 (half-turn axes "
                "180/n degrees apart), found more");
        }
      }
  }
  std::vector<Eigen::Matrix3d> without_identity;
  for (const auto& g : group) AddIfNew(&without_identity, g);
  return without_identity;
}

}  // namespace

Symmetry Symmetry::Continuous(const Eigen::Vector3d& axis) {
  Symmetry s;
  s.kind = Kind::kContinuous;
  s.axis = axis.normalized();
  return s;
}

Symmetry Symmetry::Sphere() {
  Symmetry s;
  s.kind = Kind::kSphere;
  return s;
}

Symmetry Symmetry::HalfTurnsAbout(const std::vector<Eigen::Vector3d>& axes) {
  std::vector<Eigen::Matrix3d> generators;
  for (const auto& a : axes)
    generators.push_back(Eigen::AngleAxisd(M_PI, a.normalized()).toRotationMatrix());
  Symmetry s;
  s.kind = Kind::kDiscrete;
  s.rotations = GroupFrom(generators);
  return s;
}

Symmetry Symmetry::Cube() {
  Symmetry s;
  s.kind = Kind::kDiscrete;
  s.rotations =
      GroupFrom({Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                 Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix()});
  return s;
}

Symmetry Symmetry::NFold(const Eigen::Vector3d& axis, int n) {
  Symmetry s;
  s.kind = Kind::kDiscrete;
  for (int i = 1; i < n; ++i)
    AddIfNew(&s.rotations,
             Eigen::AngleAxisd(2 * M_PI * i / n, axis.normalized()).toRotationMatrix());
  return s;
}

std::string ToString(Symmetry::Kind kind) {
  switch (kind) {
    case Symmetry::Kind::kNone:
      return "none";
    case Symmetry::Kind::kContinuous:
      return "continuous";
    case Symmetry::Kind::kDiscrete:
      return "discrete";
    case Symmetry::Kind::kSphere:
      return "sphere";
  }
  return "none";
}

}  // namespace evalrun
