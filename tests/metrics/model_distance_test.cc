#include "metrics/model_distance.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geometry/point_index.h"
#include "geometry/test_shapes.h"

namespace evalrun {
namespace {

using test::CylinderSurface;
using test::RandomBox;
using test::RandomPose;
using test::Rot;

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

Symmetry Cylinder() {
  Symmetry s = Symmetry::Continuous(kZ);
  s.rotations = {Rot(180, kX)};
  return s;
}

// ADD-S straight from its definition.
double BruteAddSMm(const Pose& est, const Pose& gt, const std::vector<Eigen::Vector3f>& points) {
  double sum = 0;
  for (const auto& x : points) {
    const Eigen::Vector3d g = gt * x.cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& y : points) best = std::min(best, (est * y.cast<double>() - g).norm());
    sum += best;
  }
  return 1000.0 * sum / points.size();
}

TEST(AddTest, KnownTranslationOffset) {
  std::mt19937 rng(2);
  const auto points = RandomBox(500, Eigen::Vector3d(0.05, 0.05, 0.05), &rng);
  const Pose gt = RandomPose(&rng);
  Pose est = gt;
  est.translation += Eigen::Vector3d(0.006, 0.0, -0.008);
  EXPECT_NEAR(AddMm(est, gt, points), 10.0, 1e-9);
  EXPECT_NEAR(AddMm(gt, est, points), 10.0, 1e-9);
}

TEST(AddTest, KnownRotationOfARing) {
  // Every point of a ring of radius 5 cm moves by 2 r sin(a / 2) under a turn a about its axis.
  std::vector<Eigen::Vector3f> ring;
  for (int k = 0; k < 360; ++k)
    ring.emplace_back(0.05 * std::cos(k * M_PI / 180), 0.05 * std::sin(k * M_PI / 180), 0.0);
  const Pose gt(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
  const Pose est(Rot(60, kZ), gt.translation);
  EXPECT_NEAR(AddMm(est, gt, ring), 50.0, 1e-6);
}

TEST(AddTest, GroundTruthIsZero) {
  std::mt19937 rng(3);
  const auto points = RandomBox(1000, Eigen::Vector3d(0.1, 0.1, 0.1), &rng);
  const PointIndex index(points);
  for (int i = 0; i < 10; ++i) {
    const Pose gt = RandomPose(&rng);
    const AddResult add = AddAndAddSMm(gt, gt, index);
    EXPECT_LT(add.add_mm, 1e-9);
    EXPECT_LT(add.adds_mm, 1e-9);
    EXPECT_LE(add.adds_mm, add.add_mm);
  }
}

TEST(AddSTest, NeverAboveAddAndEqualsItsDefinition) {
  std::mt19937 rng(4);
  const auto points = RandomBox(400, Eigen::Vector3d(0.08, 0.03, 0.05), &rng);
  const PointIndex index(points);
  for (int i = 0; i < 40; ++i) {
    const Pose gt = RandomPose(&rng);
    Pose est = gt;
    // From tiny errors, where each point's own image is its nearest, to wild ones.
    const double size = std::pow(10.0, -4 + i / 8.0);
    est.translation += size * test::RandomRotation(&rng).col(0);
    est.rotation =
        est.rotation * Rot(std::min(180.0, 1e3 * size), test::RandomRotation(&rng).col(1));
    const AddResult add = AddAndAddSMm(est, gt, index);
    EXPECT_LE(add.adds_mm, add.add_mm) << i;
    EXPECT_EQ(add.add_mm, AddMm(est, gt, points));
    EXPECT_EQ(add.adds_mm, AddSMm(est, gt, index));
    EXPECT_EQ(add.adds_mm, AddSMm(est, gt, points));
    EXPECT_NEAR(add.adds_mm, BruteAddSMm(est, gt, points), 1e-9 * (1 + add.adds_mm));
  }
}

TEST(AddSTest, ZeroForASymmetricPoseOfACylinder) {
  const int per_ring = 72;
  const auto cylinder = CylinderSurface(0.03, 0.06, 13, per_ring);
  const PointIndex index(cylinder);
  std::mt19937 rng(5);
  for (int k : {1, 5, 36, 50}) {
    const Pose gt = RandomPose(&rng);
    for (bool flip : {false, true}) {
      // A turn by whole sample steps (and the flip) maps the sample onto itself.
      const Eigen::Matrix3d s = Rot(360.0 * k / per_ring, kZ) * (flip ? Rot(180, kX) : Rot(0, kX));
      const Pose est(gt.rotation * s, gt.translation);
      const AddResult add = AddAndAddSMm(est, gt, index);
      EXPECT_LT(add.adds_mm, 1e-6) << k << flip;
      EXPECT_GT(add.add_mm, 1.0) << k << flip;
    }
    // Between sample steps: at most half the 2.6 mm spacing of the rim points.
    const Pose est(gt.rotation * Rot(360.0 * (k + 0.5) / per_ring, kZ), gt.translation);
    EXPECT_LT(AddSMm(est, gt, index), 1.4);
  }
}

TEST(ModelDiameterTest, MatchesBruteForceAndKnownShapes) {
  std::mt19937 rng(6);
  for (int n : {0, 1, 2, 50, 700}) {
    const auto points = RandomBox(n, Eigen::Vector3d(0.1, 0.04, 0.02), &rng);
    double brute = 0;
    for (const auto& a : points)
      for (const auto& b : points)
        brute = std::max(brute, (a.cast<double>() - b.cast<double>()).norm());
    EXPECT_NEAR(ModelDiameter(points), brute, 1e-12) << n;
  }
  std::vector<Eigen::Vector3f> cube;
  for (int i = 0; i < 8; ++i)
    cube.emplace_back(i & 1 ? 0.05f : -0.05f, i & 2 ? 0.05f : -0.05f, i & 4 ? 0.05f : -0.05f);
  EXPECT_NEAR(ModelDiameter(cube), 0.1 * std::sqrt(3.0), 1e-8);
  // Cylinder: the diagonal of its axial section.
  EXPECT_NEAR(ModelDiameter(CylinderSurface(0.03, 0.04, 5, 36)), 0.1, 1e-7);
}

TEST(SubsampleTest, EvenStrideAndSmallInputsKept) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 10; ++i) points.emplace_back(i, 0, 0);
  EXPECT_EQ(SubsamplePoints(points, 20).size(), 10u);
  const auto kept = SubsamplePoints(points, 4);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_EQ(kept[0].x(), 0);
  EXPECT_EQ(kept[1].x(), 2);
  EXPECT_EQ(kept[2].x(), 5);
  EXPECT_EQ(kept[3].x(), 7);
}

TEST(MssdTest, HandValuesAndSymmetries) {
  std::mt19937 rng(7);
  const auto cylinder_points = CylinderSurface(0.03, 0.04, 9, 72);
  const MetricModel cylinder(cylinder_points, Cylinder());
  const MetricModel rigid(cylinder_points, Symmetry::None());
  EXPECT_NEAR(cylinder.diameter_m(), 0.1, 1e-7);
  const Pose gt = RandomPose(&rng);
  EXPECT_LT(MssdMm(gt, gt, cylinder), 1e-9);
  Pose shifted = gt;
  shifted.translation += Eigen::Vector3d(0, 0.004, 0.003);
  EXPECT_NEAR(MssdMm(shifted, gt, rigid), 5.0, 1e-9);
  EXPECT_NEAR(MssdMm(shifted, gt, cylinder), 5.0, 1e-9);
  // Any turn about the axis, and the flip: within half a 1 %-of-diameter sampling step.
  for (double angle : {13.0, 101.5, 271.0}) {
    const Pose est(gt.rotation * Rot(angle, kZ) * Rot(180, kX), gt.translation);
    EXPECT_LT(MssdMm(est, gt, cylinder), 0.5);
    // Rigid: the farthest rim point moves by 2 r sin(a / 2) plus nothing along the axis.
    EXPECT_GT(MssdMm(est, gt, rigid), 10.0);
  }
  // A sphere: the centre's offset, whatever the rotation.
  Symmetry sphere = Symmetry::Sphere();
  const MetricModel ball(RandomBox(300, Eigen::Vector3d(0.05, 0.05, 0.05), &rng), sphere);
  Pose turned(test::RandomRotation(&rng), gt.translation + Eigen::Vector3d(0.002, 0, 0));
  EXPECT_NEAR(MssdMm(turned, gt, ball), 2.0, 1e-9);
  EXPECT_TRUE(
      std::isnan(MssdMm(gt, gt, MetricModel(std::vector<Eigen::Vector3f>(), Symmetry::None()))));
}

// MSPD by hand: a translation parallel to the image plane at depth z moves every projection by
// f * d / z pixels.
TEST(MspdTest, HandValuesAndSymmetries) {
  std::mt19937 rng(3);
  const auto cylinder_points = CylinderSurface(0.03, 0.04, 9, 72);
  const MetricModel cylinder(cylinder_points, Cylinder());
  const MetricModel rigid(cylinder_points, Symmetry::None());
  const Pinhole camera;  // f = 525
  // The model frame's points at 0.7 m straight ahead, so every point is in front.
  const Pose gt(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.7));
  EXPECT_LT(MspdPx(gt, gt, cylinder, camera), 1e-9);
  Pose shifted = gt;
  shifted.translation.x() += 0.002;
  // Every point moves by 525 * 0.002 / z px, most for the nearest (z = 0.7 - 0.03 at the rim).
  double nearest = 1e9;
  for (const auto& p : cylinder_points)
    nearest = std::min(nearest, 0.7 + static_cast<double>(p.z()));
  EXPECT_NEAR(MspdPx(shifted, gt, rigid, camera), 525 * 0.002 / nearest, 1e-6);
  // A turn about the symmetry axis: nothing to see, within the 1 % sampling.
  const Pose turned(Rot(77, kZ), gt.translation);
  EXPECT_LT(MspdPx(turned, gt, cylinder, camera), 0.01 * 0.1 * 525 / 0.6);
  EXPECT_GT(MspdPx(turned, gt, rigid, camera), 10.0);
  // A sphere: the truth turned to the estimate leaves the centre's offset.
  const MetricModel ball(RandomBox(300, Eigen::Vector3d(0.05, 0.05, 0.05), &rng),
                         Symmetry::Sphere());
  const Pose spun(test::RandomRotation(&rng), gt.translation);
  EXPECT_LT(MspdPx(spun, gt, ball, camera), 1e-6);
  EXPECT_TRUE(std::isnan(
      MspdPx(gt, gt, MetricModel(std::vector<Eigen::Vector3f>(), Symmetry::None()), camera)));
  // Mirrored through the camera centre, behind it: no image, never recalled (its projection
  // would match the truth's).
  const Pose mirrored(Eigen::Vector3d(-1, -1, 1).asDiagonal() * gt.rotation, -gt.translation);
  EXPECT_TRUE(std::isinf(MspdPx(mirrored, gt, rigid, camera)));
}

}  // namespace
}  // namespace evalrun
