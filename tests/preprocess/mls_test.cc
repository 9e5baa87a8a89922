#include "preprocess/mls.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "preprocess/normals.h"
#include "preprocess/test_scenes.h"
#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/timer.h"

namespace evalrun {
namespace {

using testing::AngleDeg;
using testing::Median;

constexpr double kDeg = M_PI / 180.0;

// The object's points with integral-image normals, rendered at `cam_from_model`.
PointSet ViewPoints(const ObjectModel& object, const Pose& cam_from_model) {
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(object, cam_from_model, Lighting{}, &view);
  const Cloud cloud = BackProject(view);
  return ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, NormalOptions{});
}

MlsOptions Enabled() {
  MlsOptions options;
  options.enabled = true;
  return options;
}

// A large sphere 3 m away (the large-object paper's far segments): ~6 mm point spacing.
TEST(Mls, UpsamplesAFarSphereAndStaysOnItsSurface) {
  const double radius = 0.15;
  // 512 segments: chords within 3 um of the true sphere.
  const ObjectModel sphere = testing::MakeSphere(radius, 512, 256, {90, 140, 200});
  const Pose cam_from_model = CamFromModelForView({20 * kDeg, 10 * kDeg, 3.0, 0});
  const PointSet sparse = ViewPoints(sphere, cam_from_model);
  ASSERT_GT(sparse.size(), 1000u);
  EXPECT_GT(MedianPointSpacing(sparse.xyz), 0.005);

  for (const MlsOptions::Method method :
       {MlsOptions::Method::kSampleLocalPlane, MlsOptions::Method::kVoxelGridDilation}) {
    SCOPED_TRACE(static_cast<int>(method));
    MlsOptions options = Enabled();
    options.method = method;
    MlsStats stats;
    const Timer timer;
    const PointSet dense = UpsampleMls(sparse, options, &stats);
    const double ms = timer.ElapsedMs();
    EXPECT_TRUE(stats.applied);
    EXPECT_EQ(stats.input_points, sparse.size());
    EXPECT_EQ(stats.output_points, dense.size());
    EXPECT_GT(dense.size(), 3 * sparse.size()) << ms << " ms";
    EXPECT_LT(MedianPointSpacing(dense.xyz), 0.5 * stats.spacing_before);
    ASSERT_TRUE(dense.has_normals());
    ASSERT_EQ(dense.rgb.size(), dense.size());

    const Eigen::Vector3f centre = cam_from_model.translation.cast<float>();
    const std::set<Rgb8> input_colours(sparse.rgb.begin(), sparse.rgb.end());
    double worst = 0;
    std::vector<double> normal_errors;
    size_t facing_away = 0, wrong_colour = 0;
    for (size_t i = 0; i < dense.size(); ++i) {
      const Eigen::Vector3f& p = dense.xyz[i];
      worst = std::max(worst, std::abs((p - centre).norm() - radius));
      normal_errors.push_back(AngleDeg(dense.normals[i], p - centre));
      facing_away += dense.normals[i].dot(-p) < 0;
      wrong_colour += input_colours.count(dense.rgb[i]) == 0;
    }
    EXPECT_LT(worst, 0.002);
    EXPECT_LT(Median(normal_errors), 3.0);
    EXPECT_EQ(facing_away, 0u);
    EXPECT_EQ(wrong_colour, 0u);  // new points take their source point's colour
  }
}

TEST(Mls, UpsamplesAFarTiltedPlaneOntoThePlane) {
  ObjectModel board = testing::MakeQuad(0.6, {200, 200, 200});
  // 40 degrees about the camera's x axis, 3.2 m away.
  const Pose cam_from_model(Eigen::Matrix3d(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitX())),
                            Eigen::Vector3d(0.05, 0, 3.2));
  const PointSet sparse = ViewPoints(board, cam_from_model);
  ASSERT_GT(sparse.size(), 1000u);
  MlsStats stats;
  const PointSet dense = UpsampleMls(sparse, Enabled(), &stats);
  EXPECT_TRUE(stats.applied);
  EXPECT_GT(dense.size(), 3 * sparse.size());
  const Eigen::Vector3d normal = cam_from_model.rotation.col(2);
  const double offset = -normal.dot(cam_from_model.translation);
  double worst = 0;
  for (const Eigen::Vector3f& p : dense.xyz) {
    worst = std::max(worst, std::abs(normal.dot(p.cast<double>()) + offset));
  }
  EXPECT_LT(worst, 0.002);
}

TEST(Mls, LeavesDenseClustersAndDisabledRunsAlone) {
  const ObjectModel sphere = testing::MakeSphere(0.05, 192, 96, {90, 140, 200});
  const PointSet near = ViewPoints(sphere, CamFromModelForView({0, 0, 0.6, 0}));
  MlsStats stats;
  const PointSet same = UpsampleMls(near, Enabled(), &stats);
  EXPECT_FALSE(stats.applied);
  EXPECT_LT(stats.spacing_before, 0.002);
  EXPECT_EQ(same.xyz, near.xyz);
  EXPECT_EQ(same.normals, near.normals);

  const PointSet off = UpsampleMls(near, MlsOptions{}, &stats);
  EXPECT_FALSE(stats.applied);
  EXPECT_EQ(off.xyz, near.xyz);

  // min_spacing 0 up-samples whatever the density.
  MlsOptions always = Enabled();
  always.min_spacing = 0;
  always.upsampling_radius = 0.001;
  always.step_size = 0.0005;
  EXPECT_GT(UpsampleMls(near, always, &stats).size(), near.size());
  EXPECT_TRUE(stats.applied);
}

TEST(Mls, Deterministic) {
  const ObjectModel sphere = testing::MakeSphere(0.15, 256, 128, {90, 140, 200});
  const PointSet sparse = ViewPoints(sphere, CamFromModelForView({0, 0, 3.0, 0}));
  const PointSet a = UpsampleMls(sparse, Enabled());
  const PointSet b = UpsampleMls(sparse, Enabled());
  EXPECT_EQ(a.xyz, b.xyz);
  EXPECT_EQ(a.normals, b.normals);
}

TEST(MlsOptions, CheckBoundsTheOutput) {
  MlsOptions options;
  options.step_size = options.upsampling_radius / 100;
  EXPECT_THROW(options.Check(), OptionError);
  options = MlsOptions{};
  options.polynomial_order = 0;
  EXPECT_THROW(options.Check(), OptionError);
  EXPECT_NO_THROW(MlsOptions{}.Check());
}

TEST(MedianPointSpacing, GridSpacing) {
  std::vector<Eigen::Vector3f> grid;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) grid.emplace_back(0.003f * x, 0.003f * y, 1.0f);
  }
  EXPECT_NEAR(MedianPointSpacing(grid), 0.003, 1e-6);
  EXPECT_EQ(MedianPointSpacing({}), 0.0);
}

}  // namespace
}  // namespace evalrun
