#include "preprocess/segmentation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "dataset/primitives.h"
#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "preprocess/table_scene.h"
#include "preprocess/test_scenes.h"
#include "render/renderer.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

using testing::PrimitiveObject;

constexpr double kDeg = M_PI / 180.0;

SegmentationOptions Enabled() {
  SegmentationOptions options;
  options.enabled = true;
  return options;
}

struct MaskScore {
  size_t truth = 0, found = 0, found_true = 0, found_table = 0;
  double recall() const { return truth ? static_cast<double>(found_true) / truth : 0; }
  double table_fraction() const { return found ? static_cast<double>(found_table) / found : 1; }
};

// Scores a segmentation against the object's mask when rendered alone and the scene's ids.
MaskScore Score(const std::vector<uint8_t>& segmented, const std::vector<uint8_t>& truth,
                const std::vector<uint8_t>& ids) {
  MaskScore score;
  for (size_t i = 0; i < segmented.size(); ++i) {
    score.truth += truth[i] != 0;
    if (segmented[i] == 0) continue;
    ++score.found;
    score.found_true += truth[i] != 0;
    score.found_table += ids[i] == 2;
  }
  return score;
}

struct Case {
  const char* name;
  Mesh mesh;
  Eigen::Matrix3d rotation;
};

std::vector<Case> Primitives() {
  const Eigen::Matrix3d upright = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d turned(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix3d lying(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  std::vector<Case> cases;
  cases.push_back({"sphere", MakeSphere(0.05, 1e-4), upright});
  cases.push_back({"box", MakeBox(Eigen::Vector3d(0.08, 0.06, 0.12)), turned});
  cases.push_back({"cylinder", MakeCylinder(0.04, 0.12, 1e-4), upright});
  cases.push_back({"lying_cylinder", MakeCylinder(0.035, 0.15, 1e-4), lying});
  cases.push_back({"cone", MakeCone(0.05, 0.1, 1e-4), upright});
  cases.push_back({"torus", MakeTorus(0.05, 0.02, 1e-4), turned});
  return cases;
}

const std::vector<ViewPoint>& Cameras() {
  static const std::vector<ViewPoint> cameras = {
      {0.3, 35 * kDeg, 0.8, 0}, {2.0, 55 * kDeg, 1.0, 0.2}, {4.0, 75 * kDeg, 0.7, 0}};
  return cameras;
}

TEST(SegmentScene, RecoversPrimitivesStandingOnATable) {
  const ObjectModel table = MakeTable(TableOptions{});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  for (Case& c : Primitives()) {
    const ObjectModel object = PrimitiveObject(c.name, std::move(c.mesh), {180, 60, 40});
    for (const ViewPoint& camera : Cameras()) {
      SCOPED_TRACE(std::string(c.name) + " elevation " + std::to_string(camera.elevation / kDeg));
      testing::TableView scene;
      testing::RenderTableView(*renderer, object, table, c.rotation, camera, &scene);
      // Ground truth: the object rendered alone. On the table it loses at most the pixels
      // where its bottom edge meets the table top (equal depth, either may win).
      RenderedView alone;
      renderer->Render(object, scene.scene.objects[0].cam_from_model, Lighting{}, &alone);
      const MaskScore visible = Score(scene.view.mask, alone.mask, scene.ids);
      EXPECT_EQ(visible.found_true, visible.found);
      EXPECT_GE(visible.recall(), 0.995);

      const SceneSegmentation result = SegmentScene(scene.cloud, Enabled());
      ASSERT_TRUE(result.plane.found);
      ASSERT_GE(result.selected, 0);
      const MaskScore score = Score(result.mask, alone.mask, scene.ids);
      EXPECT_GT(score.truth, 1000u);
      EXPECT_GE(score.recall(), 0.98);
      EXPECT_LE(score.table_fraction(), 0.02);
      std::printf("%-15s elevation %2.0f: %5zu object pixels, recall %.4f, table %.4f\n", c.name,
                  camera.elevation / kDeg, score.truth, score.recall(), score.table_fraction());
      // The table plane itself.
      const Plane& plane = result.plane.plane;
      EXPECT_LT(std::acos(std::min(1.0, plane.normal.dot(scene.scene.table_normal))), 0.1 * kDeg);
      EXPECT_NEAR(plane.offset, scene.scene.table_offset, 1e-3);
      EXPECT_EQ(result.plane.removal_band, PlaneOptions{}.min_removal_band);
    }
  }
}

TEST(SegmentScene, RecoversObjectsFromNoisyDepth) {
  const ObjectModel table = MakeTable(TableOptions{});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  std::vector<Case> cases = Primitives();
  Rng rng(11);
  std::normal_distribution<float> noise(0.0f, 0.001f);  // 1 mm, a Kinect at ~0.7 m
  for (size_t k : {0u, 1u, 4u}) {
    const ObjectModel object =
        PrimitiveObject(cases[k].name, std::move(cases[k].mesh), {180, 60, 40});
    SCOPED_TRACE(cases[k].name);
    testing::TableView scene;
    testing::RenderTableView(*renderer, object, table, cases[k].rotation, Cameras()[0], &scene);
    for (float& d : scene.view.depth) {
      if (d > 0) d += noise(rng);
    }
    BackProject(scene.view, &scene.cloud);
    const SceneSegmentation result = SegmentScene(scene.cloud, Enabled());
    ASSERT_TRUE(result.plane.found);
    // Depth noise moves a point along its ray; its distance from the table changes by
    // dz * |n . p| / z.
    std::vector<double> factors;
    for (size_t i = 0; i < scene.ids.size(); ++i) {
      if (scene.ids[i] != 2 || !scene.cloud.IsValid(i)) continue;
      const Eigen::Vector3d p = scene.cloud.xyz[i].cast<double>();
      factors.push_back(std::abs(scene.scene.table_normal.dot(p)) / p.z());
    }
    EXPECT_NEAR(result.plane.sigma / (0.001 * testing::Median(factors)), 1.0, 0.1);
    const MaskScore score = Score(result.mask, scene.view.mask, scene.ids);
    // The removal band is now 3 sigma wide and takes the object's lowest ~2 mm with it.
    EXPECT_GE(score.recall(), 0.95);
    EXPECT_LE(score.table_fraction(), 0.02);
    std::printf("noisy %-9s: %5zu object pixels, recall %.4f, table %.4f, band %.2f mm\n",
                cases[k].name, score.truth, score.recall(), score.table_fraction(),
                1e3 * result.plane.removal_band);
  }
}

TEST(SegmentScene, SelectsTheClusterTheOptionsAskFor) {
  const ObjectModel table = MakeTable(TableOptions{});
  const ObjectModel sphere = PrimitiveObject("sphere", MakeSphere(0.05, 1e-4), {180, 60, 40});
  const ObjectModel box =
      PrimitiveObject("box", MakeBox(Eigen::Vector3d(0.16, 0.1, 0.14)), {40, 60, 180});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  // The sphere at the origin, in the image centre; the larger box farther from the camera
  // (which is on the +x side) and to the side.
  const TableScene base =
      PlaceOnTable(sphere, table, Eigen::Matrix3d::Identity(), {0, 45 * kDeg, 0.8, 0});
  const Pose world_from_box(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.3, 0.12, 0.07));
  std::vector<SceneObject> objects = base.objects;
  objects.push_back({&box, base.cam_from_world * world_from_box});
  RenderedView view;
  std::vector<uint8_t> ids;
  renderer->RenderScene(objects, 0, Lighting{}, &view, &ids);
  const Cloud cloud = BackProject(view);
  size_t box_pixels = 0;
  for (uint8_t id : ids) box_pixels += id == 3;
  ASSERT_GT(box_pixels, view.CountMaskPixels());  // the box is the larger cluster

  SegmentationOptions options = Enabled();
  for (const auto select :
       {ClusteringOptions::Select::kLargest, ClusteringOptions::Select::kNearestImageCentre,
        ClusteringOptions::Select::kNearestCamera}) {
    options.clustering.select = select;
    const SceneSegmentation result = SegmentScene(cloud, options);
    ASSERT_EQ(result.clusters.size(), 2u);
    EXPECT_GT(result.clusters[0].points, result.clusters[1].points);
    size_t on_sphere = 0, on_box = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      if (result.mask[i] == 0) continue;
      on_sphere += ids[i] == 1;
      on_box += ids[i] == 3;
    }
    if (select == ClusteringOptions::Select::kLargest) {
      EXPECT_EQ(result.selected, 0);
      EXPECT_GE(on_box, box_pixels * 98 / 100);
      EXPECT_EQ(on_sphere, 0u);
    } else {
      EXPECT_EQ(result.selected, 1);
      EXPECT_GE(on_sphere, view.CountMaskPixels() * 98 / 100);
      EXPECT_EQ(on_box, 0u);
    }
  }
}

TEST(SegmentScene, WithoutATableTheObjectIsNotTakenForAPlane) {
  const ObjectModel box =
      PrimitiveObject("box", MakeBox(Eigen::Vector3d(0.2, 0.2, 0.05)), {40, 60, 180});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  // Seen from above its large top face holds most of the points, but no background plane.
  renderer->Render(box, CamFromModelForView({0.4, 50 * kDeg, 0.8, 0}), Lighting{}, &view);
  const Cloud cloud = BackProject(view);
  SegmentationOptions options = Enabled();
  options.plane.min_inlier_fraction = 0.9;
  SceneSegmentation result = SegmentScene(cloud, options);
  EXPECT_FALSE(result.plane.found);
  EXPECT_EQ(result.plane_points, 0u);
  EXPECT_EQ(result.mask, view.mask);

  // With the threshold low, the face is removed: the option is what protects it.
  options.plane.min_inlier_fraction = 0.1;
  result = SegmentScene(cloud, options);
  EXPECT_TRUE(result.plane.found);
  EXPECT_GT(result.plane_points, 0u);
}

TEST(SegmentScene, DeterministicTwiceAndInTwoThreads) {
  const ObjectModel table = MakeTable(TableOptions{});
  const ObjectModel cone = PrimitiveObject("cone", MakeCone(0.05, 0.1, 1e-4), {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  testing::TableView scene;
  testing::RenderTableView(*renderer, cone, table, Eigen::Matrix3d::Identity(), Cameras()[1],
                           &scene);
  // Noise, so that RANSAC's draws matter.
  Rng rng(5);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (float& d : scene.view.depth) {
    if (d > 0) d += noise(rng);
  }
  BackProject(scene.view, &scene.cloud);
  const SceneSegmentation first = SegmentScene(scene.cloud, Enabled());
  SceneSegmentation a, b;
  std::thread ta([&] {
    for (int i = 0; i < 3; ++i) a = SegmentScene(scene.cloud, Enabled());
  });
  std::thread tb([&] {
    for (int i = 0; i < 3; ++i) b = SegmentScene(scene.cloud, Enabled());
  });
  ta.join();
  tb.join();
  for (const SceneSegmentation* other : {&a, &b}) {
    EXPECT_EQ(other->labels, first.labels);
    EXPECT_EQ(other->mask, first.mask);
    EXPECT_EQ(other->plane.plane.normal, first.plane.plane.normal);
    EXPECT_EQ(other->plane.plane.offset, first.plane.plane.offset);
    EXPECT_EQ(other->plane.iterations, first.plane.iterations);
  }
  // Another seed draws other hypotheses but finds the same table.
  SegmentationOptions reseeded = Enabled();
  reseeded.plane.seed = 99;
  const SceneSegmentation other = SegmentScene(scene.cloud, reseeded);
  EXPECT_LT((other.plane.plane.normal - first.plane.plane.normal).norm(), 1e-3);
}

TEST(FitDominantPlane, ExactPlaneAndOrientation) {
  std::vector<Eigen::Vector3f> points;
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.8, -0.5).normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  const Eigen::Vector3d origin(0.1, 0.3, 1.5);
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      points.push_back((origin + 0.01 * (i - 30) * u + 0.01 * (j - 30) * v).cast<float>());
    }
  }
  // A line off the plane, beyond the inlier threshold.
  for (int i = 0; i < 500; ++i) points.push_back((origin + (0.02 + 0.001 * i) * n).cast<float>());
  const PlaneFit fit = FitDominantPlane(points, PlaneOptions{});
  ASSERT_TRUE(fit.found);
  // Oriented towards the camera at the origin.
  EXPECT_GT(fit.plane.offset, 0);
  EXPECT_LT(std::min((fit.plane.normal - n).norm(), (fit.plane.normal + n).norm()), 1e-5);
  EXPECT_NEAR(std::abs(fit.plane.SignedDistance(origin)), 0, 1e-5);
  EXPECT_EQ(fit.inliers, 3600u);
  EXPECT_DOUBLE_EQ(fit.removal_band, PlaneOptions{}.min_removal_band);
}

TEST(TableScene, ObjectRestsOnTheTableBelowTheCamera) {
  const ObjectModel table = MakeTable(TableOptions{});
  const ObjectModel torus = PrimitiveObject("torus", MakeTorus(0.05, 0.02, 1e-4), {1, 2, 3});
  const Eigen::Matrix3d rotation(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0).normalized()));
  const ViewPoint camera{1.0, 40 * kDeg, 0.9, 0};
  const TableScene scene = PlaceOnTable(torus, table, rotation, camera);
  double lowest = 1e9;
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : torus.mesh.positions) {
    const Eigen::Vector3d w = scene.world_from_model * p.cast<double>();
    lowest = std::min(lowest, w.z());
    box.extend(w);
  }
  EXPECT_NEAR(lowest, 0, 1e-9);
  EXPECT_NEAR(box.center().x(), 0, 1e-9);
  EXPECT_NEAR(box.center().y(), 0, 1e-9);
  // The camera: distance from the object's centre, height from elevation.
  const Eigen::Vector3d eye = scene.cam_from_world.Inverse().translation;
  EXPECT_NEAR((eye - box.center()).norm(), camera.distance, 1e-9);
  EXPECT_NEAR(eye.z() - box.center().z(), camera.distance * std::sin(camera.elevation), 1e-9);
  EXPECT_NEAR(scene.table_offset, eye.z(), 1e-9);
  ASSERT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(scene.objects[0].object, &torus);
  EXPECT_EQ(scene.objects[1].object, &table);
  // The table's top face is z = 0 of its model frame.
  EXPECT_NEAR(table.mesh.Bounds().max().z(), 0, 1e-7);
  EXPECT_THROW(PlaceOnTable(torus, table, rotation, {0, -0.1, 0.9, 0}), InputError);
}

TEST(SegmentationOptions, CheckNamesTheNestedKey) {
  SegmentationOptions options;
  options.plane.min_removal_band = 1.0;
  try {
    options.Check();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "plane.min_removal_band");
  }
}

}  // namespace
}  // namespace evalrun
