#include "metrics/pose_error.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geometry/test_shapes.h"

namespace evalrun {
namespace {

using test::RandomPose;
using test::RandomRotation;
using test::Rot;

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kY = Eigen::Vector3d::UnitY();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

// A cylinder about z: every turn about its axis, each also flipped end over end.
Symmetry Cylinder(const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  Symmetry s = Symmetry::Continuous(kZ);
  s.rotations = {Rot(180, kX)};
  s.origin = origin;
  return s;
}

// The pose that a symmetry transform (model_from_model) makes indistinguishable from `gt`.
Pose Equivalent(const Pose& gt, const Eigen::Matrix3d& s, const Eigen::Vector3d& origin) {
  return gt * Pose(s, origin - s * origin);
}

TEST(RotationAngleTest, ExactAtZeroAndAccurateEverywhere) {
  EXPECT_EQ(RotationAngle(Eigen::Matrix3d::Identity()), 0.0);
  EXPECT_NEAR(RotationAngle(Rot(90, kX)), M_PI / 2, 1e-15);
  EXPECT_NEAR(RotationAngle(Rot(180, kY)), M_PI, 1e-15);
  EXPECT_NEAR(RotationAngle(Rot(1e-7, kZ)), 1e-7 * M_PI / 180, 1e-22);
  EXPECT_NEAR(RotationAngle(Rot(179.9999, kZ)), 179.9999 * M_PI / 180, 1e-13);
  // acos((trace - 1) / 2) gives ~2e-8 rad for a product of a rotation with its transpose.
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d r = RandomRotation(&rng);
    EXPECT_LT(RotationAngle(r.transpose() * r), 1e-15);
  }
}

TEST(RotationErrorTest, NinetyDegreesAboutX) {
  const Pose gt(Rot(30, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(0.1, 0, 0.8));
  const Pose est(gt.rotation * Rot(90, kX), gt.translation);
  EXPECT_NEAR(RotationErrorDeg(est, gt), 90.0, 1e-12);
  EXPECT_NEAR(RotationErrorDeg(gt, est), 90.0, 1e-12);
  EXPECT_NEAR(TranslationErrorMm(est, gt), 0.0, 1e-12);
}

TEST(RotationErrorTest, GroundTruthIsZeroForEveryKind) {
  std::mt19937 rng(2);
  for (const Symmetry& s : {Symmetry::None(), Cylinder(Eigen::Vector3d(0.01, 0.02, 0.03)),
                            Symmetry::Cube(), Symmetry::Sphere(), Symmetry::NFold(kY, 6)}) {
    for (int i = 0; i < 20; ++i) {
      const Pose gt = RandomPose(&rng);
      EXPECT_LT(RotationErrorDeg(gt, gt, s), 1e-12) << ToString(s.kind);
      EXPECT_EQ(TranslationErrorMm(gt, gt, s), 0.0) << ToString(s.kind);
    }
  }
}

TEST(RotationErrorTest, CylinderTurnedAboutItsAxisIsZero) {
  std::mt19937 rng(3);
  // The axis through a point that is not the model origin: the turn moves the model origin.
  const Eigen::Vector3d origin(0.02, -0.01, 0.05);
  const Symmetry cylinder = Cylinder(origin);
  for (double angle : {0.0, 1.0, 17.0, 90.0, 179.0, 180.0, 250.0, 359.9}) {
    const Pose gt = RandomPose(&rng);
    const Pose est = Equivalent(gt, Rot(angle, kZ), origin);
    EXPECT_LT(RotationErrorDeg(est, gt, cylinder), 1e-6) << angle;
    EXPECT_LT(TranslationErrorMm(est, gt, cylinder), 1e-9) << angle;
    if (angle > 1 && angle < 359) {
      EXPECT_GT(RotationErrorDeg(est, gt), 0.9) << "without the symmetry";
    }
  }
}

TEST(RotationErrorTest, CylinderFlippedEndOverEndIsZero) {
  std::mt19937 rng(4);
  const Eigen::Vector3d origin(0, 0, 0.04);
  const Pose gt = RandomPose(&rng);
  for (const Eigen::Vector3d& flip_axis : {kX, kY, Eigen::Vector3d(1, 1, 0)}) {
    // A half turn about any axis perpendicular to z is the listed flip composed with a turn.
    const Pose est = Equivalent(gt, Rot(180, flip_axis), origin);
    EXPECT_LT(RotationErrorDeg(est, gt, Cylinder(origin)), 1e-6);
    EXPECT_LT(TranslationErrorMm(est, gt, Cylinder(origin)), 1e-9);
    // A cone (no flip) flipped is as wrong as it gets.
    Symmetry cone = Symmetry::Continuous(kZ);
    cone.origin = origin;
    EXPECT_NEAR(RotationErrorDeg(est, gt, cone), 180.0, 1e-6);
  }
}

TEST(RotationErrorTest, CylinderAxisTiltedByTenDegrees) {
  std::mt19937 rng(5);
  for (int i = 0; i < 20; ++i) {
    const Pose gt = RandomPose(&rng);
    // Tilt by 10 degrees, then any turn about the axis and optionally a flip: still 10.
    const Eigen::Matrix3d s = Rot(i * 37.0, kZ) * (i % 2 ? Rot(180, kX) : Rot(0, kX));
    const Pose est(gt.rotation * Rot(10, Eigen::Vector3d(std::cos(i), std::sin(i), 0)) * s,
                   gt.translation);
    EXPECT_NEAR(RotationErrorDeg(est, gt, Cylinder()), 10.0, 1e-9);
  }
}

// The closed form (only the axis counts) against a brute-force minimum over sampled turns.
TEST(RotationErrorTest, ContinuousClosedFormMatchesSampledMinimum) {
  std::mt19937 rng(6);
  const Symmetry cylinder = Cylinder();
  for (int i = 0; i < 30; ++i) {
    const Pose gt = RandomPose(&rng), est = RandomPose(&rng);
    double sampled = 1e9;
    for (const Eigen::Matrix3d& flip :
         {Eigen::Matrix3d(Eigen::Matrix3d::Identity()), cylinder.rotations[0]})
      for (int k = 0; k < 7200; ++k)
        sampled = std::min(sampled, RotationAngle(est.rotation.transpose() * gt.rotation *
                                                  Rot(k * 0.05, kZ) * flip));
    const double closed = RotationErrorDeg(est, gt, cylinder);
    EXPECT_LE(closed, sampled * 180 / M_PI + 1e-9);
    EXPECT_NEAR(closed, sampled * 180 / M_PI, 0.03);
  }
}

TEST(RotationErrorTest, CubeByNinetyIsZeroByFortyFiveIsFortyFive) {
  std::mt19937 rng(7);
  const Symmetry cube = Symmetry::Cube();
  ASSERT_EQ(cube.rotations.size(), 23u);
  const Pose gt = RandomPose(&rng);
  for (const Eigen::Vector3d& axis : {kX, kY, kZ}) {
    EXPECT_LT(RotationErrorDeg(Pose(gt.rotation * Rot(90, axis), gt.translation), gt, cube), 1e-6);
    EXPECT_NEAR(RotationErrorDeg(Pose(gt.rotation * Rot(45, axis), gt.translation), gt, cube), 45.0,
                1e-9);
    EXPECT_NEAR(RotationErrorDeg(Pose(gt.rotation * Rot(-30, axis), gt.translation), gt, cube),
                30.0, 1e-9);
  }
  for (const Eigen::Matrix3d& s : cube.rotations)
    EXPECT_LT(RotationErrorDeg(Pose(gt.rotation * s, gt.translation), gt, cube), 1e-6);
}

TEST(RotationErrorTest, SphereIsZeroAlwaysAndTranslationIsTheCentres) {
  std::mt19937 rng(8);
  Symmetry sphere = Symmetry::Sphere();
  sphere.origin = Eigen::Vector3d(0.0, 0.0, 0.03);
  for (int i = 0; i < 20; ++i) {
    const Pose gt = RandomPose(&rng), est = RandomPose(&rng);
    EXPECT_EQ(RotationErrorDeg(est, gt, sphere), 0.0);
    // Any rotation about the centre, plus a 7 mm shift of the centre.
    const Eigen::Vector3d shift = 0.007 * test::RandomRotation(&rng).col(0);
    Pose moved = Equivalent(gt, RandomRotation(&rng), sphere.origin);
    moved.translation += shift;
    EXPECT_NEAR(TranslationErrorMm(moved, gt, sphere), 7.0, 1e-9);
  }
}

TEST(TranslationErrorTest, PlainOffsetInMillimetres) {
  const Pose gt(Rot(20, kY), Eigen::Vector3d(0, 0, 1));
  const Pose est(gt.rotation, gt.translation + Eigen::Vector3d(0.003, 0.004, 0));
  EXPECT_NEAR(TranslationErrorMm(est, gt), 5.0, 1e-12);
  EXPECT_NEAR(TranslationErrorMm(est, gt, Symmetry::Cube()), 5.0, 1e-12);
}

TEST(TranslationErrorTest, DiscreteSymmetryAboutAnOffsetOrigin) {
  std::mt19937 rng(9);
  Symmetry four_fold = Symmetry::NFold(kZ, 4);
  four_fold.origin = Eigen::Vector3d(0.05, 0, 0);  // the axis does not pass the model origin
  const Pose gt = RandomPose(&rng);
  const Pose est = Equivalent(gt, four_fold.rotations[0], four_fold.origin);
  EXPECT_LT(RotationErrorDeg(est, gt, four_fold), 1e-6);
  EXPECT_LT(TranslationErrorMm(est, gt, four_fold), 1e-9);
  // The model origin itself moved 50 sqrt(2) mm: a symmetry-blind error would say so.
  EXPECT_NEAR(TranslationErrorMm(est, gt), 50.0 * std::sqrt(2.0), 1e-9);
  // With the rotation exact up to the symmetry, the error is that of the equivalent truth.
  Pose shifted = est;
  shifted.translation += Eigen::Vector3d(0.001, -0.002, 0.002);
  EXPECT_NEAR(TranslationErrorMm(shifted, gt, four_fold), 3.0, 1e-9);
}

TEST(SymmetryTransformsTest, IdentityFirstAndEveryTransformKeepsTheOrigin) {
  const Eigen::Vector3d origin(0.01, 0.02, 0.03);
  Symmetry cylinder = Cylinder(origin);
  const auto transforms = SymmetryTransforms(cylinder, 2 * M_PI / 100);
  ASSERT_EQ(transforms.size(), 200u);
  EXPECT_EQ((transforms[0].rotation - Eigen::Matrix3d::Identity()).norm(), 0.0);
  EXPECT_EQ(transforms[0].translation.norm(), 0.0);
  for (const Pose& t : transforms) EXPECT_LT((t * origin - origin).norm(), 1e-15);
  EXPECT_EQ(SymmetryTransforms(Symmetry::Cube(), 0.1).size(), 24u);
  EXPECT_EQ(SymmetryTransforms(Symmetry::None(), 0.1).size(), 1u);
  EXPECT_THROW(SymmetryTransforms(Symmetry::Sphere(), 0.1), std::logic_error);
}

TEST(YawErrorTest, IsTheTurnAboutTheVerticalOnly) {
  const Pose gt(Rot(40, Eigen::Vector3d(1, 2, 0.5)), Eigen::Vector3d(0.1, 0, 0.8));
  // est = gt turned about the model's z by 30 degrees: the yaw error is 30 ...
  const Pose yawed(gt.rotation * Rot(30, kZ), gt.translation);
  EXPECT_NEAR(YawErrorDeg(yawed, gt), 30, 1e-9);
  EXPECT_NEAR(YawErrorDeg(Pose(gt.rotation * Rot(-150, kZ), gt.translation), gt), 150, 1e-9);
  // ... a tilt about the model's x is no yaw at all, and a yaw plus a tilt is the yaw.
  EXPECT_NEAR(YawErrorDeg(Pose(gt.rotation * Rot(25, kX), gt.translation), gt), 0, 1e-9);
  EXPECT_NEAR(YawErrorDeg(Pose(gt.rotation * Rot(20, kZ) * Rot(10, kX), gt.translation), gt), 20,
              0.5);
  EXPECT_NEAR(YawErrorDeg(gt, gt), 0, 1e-12);
  // Upside down (a half turn about the model's x, any yaw): as wrong as a yaw can be.
  for (double yaw : {0.0, 40.0, 170.0})
    EXPECT_EQ(YawErrorDeg(Pose(gt.rotation * Rot(180, kX) * Rot(yaw, kZ), gt.translation), gt),
              180);
}

TEST(YawErrorTest, SymmetriesAboutTheVerticalMakeEveryYawRight) {
  const Pose gt(Rot(10, kY), Eigen::Vector3d(0, 0, 1));
  const Pose yawed(gt.rotation * Rot(100, kZ), gt.translation);
  EXPECT_EQ(YawErrorDeg(yawed, gt, Cylinder()), 0);
  EXPECT_EQ(YawErrorDeg(yawed, gt, Symmetry::Sphere()), 0);
  // A half turn about z (a box seen from its ends alike): 170 degrees off is 10 off.
  const Symmetry half_turn = Symmetry::HalfTurnsAbout({kZ});
  EXPECT_NEAR(YawErrorDeg(Pose(gt.rotation * Rot(170, kZ), gt.translation), gt, half_turn), 10,
              1e-9);
}

}  // namespace
}  // namespace evalrun
