#include "preprocess/normals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "dataset/primitives.h"
#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "preprocess/test_scenes.h"
#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/random.h"

namespace evalrun {
namespace {

using testing::AngleDeg;
using testing::Median;
using testing::Percentile;

constexpr double kDeg = M_PI / 180.0;

Pose Translation(double x, double y, double z) {
  return Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, z));
}

void ExpectUnitFiniteAndFacingTheCamera(const PointSet& points) {
  ASSERT_TRUE(points.has_normals());
  ASSERT_EQ(points.rgb.size(), points.size());
  size_t bad = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& n = points.normals[i];
    bad += !n.allFinite() || !points.xyz[i].allFinite() || std::abs(n.norm() - 1.0f) > 1e-4f ||
           n.dot(-points.xyz[i]) < 0;
  }
  EXPECT_EQ(bad, 0u);
}

TEST(IntegralNormals, RenderedSpherePointsRadiallyTowardsTheCamera) {
  const double radius = 0.05;
  const ObjectModel sphere = testing::MakeSphere(radius, 192, 96, {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  Cloud cloud;
  for (const ViewPoint& vp : std::vector<ViewPoint>{
           {0, 0, 0.6, 0}, {50 * kDeg, 30 * kDeg, 0.9, 0}, {200 * kDeg, -20 * kDeg, 1.8, 0.5}}) {
    SCOPED_TRACE(vp.distance);
    const Pose cam_from_model = CamFromModelForView(vp);
    renderer->Render(sphere, cam_from_model, Lighting{}, &view);
    BackProject(view, &cloud);
    NormalStats stats;
    const PointSet points =
        ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, NormalOptions{}, &stats);
    ExpectUnitFiniteAndFacingTheCamera(points);
    EXPECT_EQ(stats.input_points, view.CountMaskPixels());
    EXPECT_EQ(stats.output_points, points.size());
    EXPECT_EQ(stats.dropped_points, 0u);
    const Eigen::Vector3f centre = cam_from_model.translation.cast<float>();
    std::vector<double> errors;
    for (size_t i = 0; i < points.size(); ++i) {
      errors.push_back(AngleDeg(points.normals[i], points.xyz[i] - centre));
    }
    EXPECT_LT(Median(errors), 1.0);
    // Far away the silhouette ring, fitted from 3x3 neighbours, is a larger share.
    EXPECT_LT(Percentile(errors, 0.95), vp.distance < 1 ? 4.5 : 8.0);
  }
}

TEST(IntegralNormals, EmptyMaskMeansEveryPoint) {
  const ObjectModel sphere = testing::MakeSphere(0.05, 96, 48, {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(sphere, Translation(0, 0, 0.7), Lighting{}, &view);
  const Cloud cloud = BackProject(view);
  const PointSet all = ExtractPointsWithNormals(cloud, {}, view.intrinsics, NormalOptions{});
  const PointSet masked =
      ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, NormalOptions{});
  EXPECT_EQ(all.xyz, masked.xyz);
  EXPECT_EQ(all.normals, masked.normals);
}

// The object's normals are the same whether it stands on a table or floats alone: only masked
// points enter the windows.
TEST(IntegralNormals, BackgroundDoesNotChangeTheObjectsNormals) {
  const ObjectModel sphere = testing::MakeSphere(0.05, 96, 48, {180, 60, 40});
  const ObjectModel table = MakeTable(TableOptions{});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  testing::TableView scene;
  testing::RenderTableView(*renderer, sphere, table, Eigen::Matrix3d::Identity(),
                           {30 * kDeg, 45 * kDeg, 0.8, 0}, &scene);
  RenderedView alone;
  renderer->Render(sphere, scene.scene.objects[0].cam_from_model, Lighting{}, &alone);
  ASSERT_EQ(alone.mask, scene.view.mask);
  const Cloud alone_cloud = BackProject(alone);
  const PointSet on_table =
      ExtractPointsWithNormals(scene.cloud, scene.view.mask, scene.view.intrinsics, {});
  const PointSet floating = ExtractPointsWithNormals(alone_cloud, alone.mask, alone.intrinsics, {});
  ASSERT_GT(on_table.size(), 2000u);
  EXPECT_EQ(on_table.xyz, floating.xyz);
  EXPECT_EQ(on_table.normals, floating.normals);
}

// A cube in front of a wall, both in the mask: windows must not reach across the depth jump,
// or the wall's normals near the cube's silhouette (and the cube's near its edges) would tilt.
TEST(IntegralNormals, WindowsStopAtDepthDiscontinuities) {
  const ObjectModel wall =
      testing::PrimitiveObject("wall", MakeBox(Eigen::Vector3d(0.6, 0.6, 0.02)), {200, 200, 200});
  const ObjectModel cube = testing::MakeCube(0.08, {30, 160, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  // The wall faces the camera 0.9 m away, the cube's front face 0.2 m in front of it.
  const Pose cam_from_wall = Translation(0, 0, 0.91);
  const Pose cam_from_cube = Translation(0.02, -0.01, 0.74);
  RenderedView view;
  std::vector<uint8_t> ids;
  renderer->RenderScene({{&wall, cam_from_wall}, {&cube, cam_from_cube}}, 0, Lighting{}, &view,
                        &ids);
  const Cloud cloud = BackProject(view);
  NormalStats stats;
  const PointSet points = ExtractPointsWithNormals(cloud, {}, view.intrinsics, {}, &stats);
  ExpectUnitFiniteAndFacingTheCamera(points);
  EXPECT_GT(stats.edge_points, 100u);
  EXPECT_EQ(stats.dropped_points, 0u);
  // Both visible faces (the wall's front, the cube's front) face -z, towards the camera.
  std::vector<double> errors;
  for (size_t i = 0; i < points.size(); ++i) {
    errors.push_back(AngleDeg(points.normals[i], Eigen::Vector3f(0, 0, -1)));
  }
  EXPECT_LT(Percentile(errors, 0.999), 1.0);
  EXPECT_LT(*std::max_element(errors.begin(), errors.end()), 10.0);
}

TEST(IntegralNormals, NoisyCloudWithIsolatedPointsIsNanFree) {
  const ObjectModel sphere = testing::MakeSphere(0.08, 96, 48, {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(sphere, Translation(0, 0, 0.8), Lighting{}, &view);
  Rng rng(7);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (float& d : view.depth) {
    if (d > 0) d += noise(rng);
  }
  // Isolated flying pixels around the sphere, and a one-pixel-wide line (no plane to fit).
  const int w = view.width();
  for (int k = 0; k < 20; ++k) {
    const size_t i = static_cast<size_t>(view.y_begin + 2 + 3 * k) * w + view.x_begin + 1;
    if (view.depth[i] == 0) {
      view.depth[i] = 0.6f;
      view.mask[i] = 255;
    }
  }
  const Cloud cloud = BackProject(view);
  NormalStats stats;
  const PointSet points = ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, {}, &stats);
  ExpectUnitFiniteAndFacingTheCamera(points);
  EXPECT_EQ(stats.input_points, stats.output_points + stats.dropped_points);
  EXPECT_GE(stats.dropped_points, 1u);
  EXPECT_GT(points.size(), view.CountMaskPixels() * 95 / 100);
}

TEST(IntegralNormals, DeterministicTwiceAndInTwoThreads) {
  const ObjectModel& banana = testing::Banana();
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  const Eigen::Vector3d c = banana.mesh.Bounds().center().cast<double>();
  renderer->Render(banana,
                   CamFromModelForView({1.0, 0.5, 0.6, 0}) * Translation(-c.x(), -c.y(), -c.z()),
                   Lighting{}, &view);
  const Cloud cloud = BackProject(view);
  const PointSet first = ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, {});
  ASSERT_GT(first.size(), 1000u);
  PointSet a, b;
  std::thread ta([&] {
    for (int i = 0; i < 3; ++i) a = ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, {});
  });
  std::thread tb([&] {
    for (int i = 0; i < 3; ++i) b = ExtractPointsWithNormals(cloud, view.mask, view.intrinsics, {});
  });
  ta.join();
  tb.join();
  EXPECT_EQ(a.xyz, first.xyz);
  EXPECT_EQ(a.normals, first.normals);
  EXPECT_EQ(b.normals, first.normals);
  EXPECT_EQ(b.rgb, first.rgb);
}

PointSet SpherePoints(double radius, const Eigen::Vector3f& centre, int count) {
  // The camera-facing half of a sphere (golden-angle spiral), as a view would see it.
  PointSet points;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = -1.0 + (i + 0.5) / count;  // towards the camera at the origin: -z
    const double r = std::sqrt(1 - z * z);
    const Eigen::Vector3f d(static_cast<float>(r * std::cos(golden * i)),
                            static_cast<float>(r * std::sin(golden * i)), static_cast<float>(z));
    points.xyz.push_back(centre + static_cast<float>(radius) * d);
    points.rgb.push_back({static_cast<uint8_t>(i % 256), 0, 0});
  }
  return points;
}

TEST(PcaNormals, KnnAndRadiusOnSpherePoints) {
  const Eigen::Vector3f centre(0.05f, -0.02f, 1.0f);
  for (const NormalOptions::Search search :
       {NormalOptions::Search::kKnn, NormalOptions::Search::kRadius}) {
    PointSet points = SpherePoints(0.1, centre, 4000);
    NormalOptions options;
    options.search = search;
    NormalStats stats;
    EstimateNormals(options, &points, &stats);
    EXPECT_EQ(stats.dropped_points, 0u);
    ASSERT_EQ(points.size(), 4000u);
    ExpectUnitFiniteAndFacingTheCamera(points);
    std::vector<double> errors;
    for (size_t i = 0; i < points.size(); ++i) {
      errors.push_back(AngleDeg(points.normals[i], points.xyz[i] - centre));
      EXPECT_EQ(points.rgb[i][0], i % 256);  // colours stay with their points
    }
    EXPECT_LT(Median(errors), 2.0);
  }
}

TEST(PcaNormals, PointsWithoutNeighboursAreDropped) {
  PointSet points = SpherePoints(0.1, Eigen::Vector3f(0, 0, 1), 2000);
  points.xyz.push_back(Eigen::Vector3f(1, 1, 1));  // alone, 1 m from the rest
  points.rgb.push_back({1, 2, 3});
  NormalOptions options;
  options.search = NormalOptions::Search::kRadius;
  NormalStats stats;
  EstimateNormals(options, &points, &stats);
  EXPECT_EQ(stats.dropped_points, 1u);
  EXPECT_EQ(points.size(), 2000u);
  ExpectUnitFiniteAndFacingTheCamera(points);
}

TEST(NormalOptions, CheckNamesTheKey) {
  NormalOptions options;
  options.max_window = 0;
  try {
    options.Check();
    FAIL() << "expected an OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "max_window");
  }
}

}  // namespace
}  // namespace evalrun
