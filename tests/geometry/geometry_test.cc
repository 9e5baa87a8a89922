#include <cmath>

#include <gtest/gtest.h>

#include "geometry/pose.h"
#include "geometry/symmetry.h"
#include "geometry/view_sampling.h"

namespace evalrun {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(PoseTest, ComposeAndInvert) {
  const Pose a(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
               Eigen::Vector3d(0.1, -0.2, 0.5));
  const Pose identity = a * a.Inverse();
  EXPECT_LT((identity.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT(identity.translation.norm(), 1e-12);
  const Eigen::Vector3d x(0.3, 0.4, 0.5);
  EXPECT_LT(((a * a) * x - a * (a * x)).norm(), 1e-12);
  const auto m = a.ToRowMajor();
  EXPECT_DOUBLE_EQ(m[3], 0.1);
  EXPECT_DOUBLE_EQ(m[15], 1.0);
  EXPECT_NEAR(RotationAngleBetween(a.rotation, Eigen::Matrix3d::Identity()), 0.3, 1e-12);
}

TEST(ViewSamplingTest, CameraLooksAtOriginWithModelUpAsImageUp) {
  for (double azimuth : {0.0, 1.0, 3.0}) {
    for (double elevation : {10 * kDeg, 45 * kDeg, 89 * kDeg}) {
      const ViewPoint view{azimuth, elevation, 0.8, 0};
      const Pose cam_from_model = CamFromModelForView(view);
      const Eigen::Vector3d origin_in_cam = cam_from_model * Eigen::Vector3d::Zero();
      EXPECT_LT((origin_in_cam - Eigen::Vector3d(0, 0, 0.8)).norm(), 1e-12);
      // Model +z points up in the image (negative camera y) for elevations below 90 deg.
      const Eigen::Vector3d up_in_cam = cam_from_model.rotation * Eigen::Vector3d::UnitZ();
      EXPECT_LT(up_in_cam.y(), -1e-3);
      EXPECT_NEAR(up_in_cam.x(), 0, 1e-12);
      EXPECT_NEAR(cam_from_model.rotation.determinant(), 1.0, 1e-12);
    }
  }
  // Roll turns the image: model up moves off the image's vertical.
  const Pose rolled = CamFromModelForView({0, 30 * kDeg, 0.8, 20 * kDeg});
  EXPECT_GT(std::abs((rolled.rotation * Eigen::Vector3d::UnitZ()).x()), 0.1);
}

TEST(ViewSamplingTest, VcshGridHas1260Views) {
  const auto views = GridViews(GridViewOptions{});
  ASSERT_EQ(views.size(), 1260u);
  EXPECT_NEAR(views.front().elevation, 10 * kDeg, 1e-12);
  EXPECT_NEAR(views.back().elevation, 70 * kDeg, 1e-12);
  EXPECT_NEAR(views[1].azimuth - views[0].azimuth, 2 * kDeg, 1e-12);
}

TEST(ViewSamplingTest, FibonacciCoversTheSphereEvenly) {
  const auto views = FibonacciViews(1000, 1.0);
  ASSERT_EQ(views.size(), 1000u);
  int upper = 0;
  for (const auto& v : views) upper += v.elevation > 0;
  EXPECT_EQ(upper, 500);
  EXPECT_LT(FibonacciViews(1000, 1.0, 0.0).size(), 510u);
}

TEST(ViewSamplingTest, RandomViewsAreSeededAndInRange) {
  RandomViewRanges ranges;
  ranges.elevation_min = 10 * kDeg;
  ranges.elevation_max = 70 * kDeg;
  ranges.roll_min = -0.2;
  ranges.roll_max = 0.2;
  ranges.distance_min = 0.5;
  ranges.distance_max = 1.5;
  Rng a(42), b(42), c(43);
  const auto va = RandomViews(200, ranges, a), vb = RandomViews(200, ranges, b),
             vc = RandomViews(200, ranges, c);
  EXPECT_EQ(va[17].azimuth, vb[17].azimuth);
  EXPECT_NE(va[17].azimuth, vc[17].azimuth);
  for (const auto& v : va) {
    EXPECT_GE(v.elevation, 10 * kDeg - 1e-12);
    EXPECT_LE(v.elevation, 70 * kDeg + 1e-12);
    EXPECT_GE(v.distance, 0.5);
    EXPECT_LE(v.distance, 1.5);
    EXPECT_LE(std::abs(v.roll), 0.2);
  }
}

TEST(SymmetryTest, GroupsHaveTheRightSize) {
  EXPECT_EQ(Symmetry::Cube().rotations.size(), 23u);
  EXPECT_EQ(Symmetry::HalfTurnsAbout({Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()})
                .rotations.size(),
            3u);
  EXPECT_EQ(Symmetry::NFold(Eigen::Vector3d::UnitZ(), 4).rotations.size(), 3u);
  for (const auto& r : Symmetry::Cube().rotations) EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
}

}  // namespace
}  // namespace evalrun
