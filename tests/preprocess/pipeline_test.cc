#include "preprocess/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "config/document.h"
#include "config/fields.h"
#include "dataset/primitives.h"
#include "preprocess/table_scene.h"
#include "preprocess/test_scenes.h"
#include "render/renderer.h"
#include "util/error.h"

namespace evalrun {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Preprocess, TableSceneEndToEnd) {
  const ObjectModel table = MakeTable(TableOptions{});
  const ObjectModel cylinder =
      testing::PrimitiveObject("cylinder", MakeCylinder(0.04, 0.12, 1e-4), {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  testing::TableView scene;
  testing::RenderTableView(*renderer, cylinder, table, Eigen::Matrix3d::Identity(),
                           {0.5, 40 * kDeg, 0.8, 0}, &scene);

  // With the ground-truth mask and nothing else: every object pixel, with a normal.
  PreprocessOptions plain;
  PreprocessReport report;
  const PointSet reference =
      Preprocess(scene.cloud, scene.view.mask, scene.view.intrinsics, plain, &report);
  EXPECT_EQ(report.object_pixels, scene.view.CountMaskPixels());
  EXPECT_EQ(reference.size(), report.normals.output_points);
  EXPECT_EQ(report.output_points, reference.size());
  EXPECT_FALSE(report.segmented);
  EXPECT_GE(report.normals_ms, 0);
  EXPECT_EQ(report.mls_ms, 0);

  // Segmentation, outlier and cluster filters, and a voxel grid.
  PreprocessOptions options;
  options.segmentation.enabled = true;
  options.outliers.enabled = true;
  options.small_clusters.enabled = true;
  options.voxel.enabled = true;
  options.voxel.leaf_size = 0.004;
  std::vector<uint8_t> object_mask;
  const PointSet points =
      Preprocess(scene.cloud, {}, scene.view.intrinsics, options, &report, &object_mask);
  EXPECT_TRUE(report.segmented);
  EXPECT_TRUE(report.plane.found);
  EXPECT_GE(report.object_pixels, scene.view.CountMaskPixels() * 98 / 100);
  // A clean render has no flying pixels, but its grazing silhouette points are sparse in 3-D
  // and some of them count as outliers.
  EXPECT_LT(report.outliers_removed, report.object_pixels / 25);
  size_t on_table = 0, kept = 0;
  for (size_t i = 0; i < object_mask.size(); ++i) {
    if (object_mask[i] == 0) continue;
    ++kept;
    on_table += scene.ids[i] == 2;
  }
  EXPECT_EQ(kept, report.object_pixels - report.outliers_removed - report.cluster_points_removed);
  EXPECT_LE(on_table, kept / 50);
  ASSERT_TRUE(points.has_normals());
  EXPECT_LT(points.size(), reference.size() / 2);  // voxels of 4 mm over ~1.5 mm pixels
  EXPECT_EQ(report.output_points, points.size());
  EXPECT_GE(report.total_ms, report.segmentation_ms + report.normals_ms + report.voxel_ms);
  for (const Eigen::Vector3f& n : points.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-5f);

  // MLS on: this cluster is dense (0.8 m), so it is measured and left alone.
  options.mls.enabled = true;
  Preprocess(scene.cloud, {}, scene.view.intrinsics, options, &report);
  EXPECT_FALSE(report.mls.applied);
  EXPECT_GT(report.mls.spacing_before, 0);
}

TEST(Preprocess, FarClusterIsUpsampled) {
  const ObjectModel table = MakeTable(TableOptions{});
  const ObjectModel box =
      testing::PrimitiveObject("box", MakeBox(Eigen::Vector3d(0.4, 0.3, 0.5)), {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  testing::TableView scene;
  testing::RenderTableView(*renderer, box, table, Eigen::Matrix3d::Identity(),
                           {0.5, 30 * kDeg, 3.0, 0}, &scene);
  PreprocessOptions options;
  options.segmentation.enabled = true;
  options.mls.enabled = true;
  PreprocessReport report;
  const PointSet points = Preprocess(scene.cloud, {}, scene.view.intrinsics, options, &report);
  EXPECT_TRUE(report.segmented);
  EXPECT_TRUE(report.mls.applied);
  EXPECT_GT(report.mls_ms, 0);
  EXPECT_GT(points.size(), 3 * report.normals.output_points);
}

// Every step on, twice and in two threads at once: the same points, bit for bit.
TEST(Preprocess, DeterministicTwiceAndInTwoThreads) {
  const ObjectModel table = MakeTable(TableOptions{});
  const ObjectModel cone =
      testing::PrimitiveObject("cone", MakeCone(0.2, 0.4, 1e-4), {180, 60, 40});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  testing::TableView scene;
  testing::RenderTableView(*renderer, cone, table, Eigen::Matrix3d::Identity(),
                           {1.0, 35 * kDeg, 2.8, 0}, &scene);
  PreprocessOptions options;
  options.segmentation.enabled = true;
  options.outliers.enabled = true;
  options.small_clusters.enabled = true;
  options.mls.enabled = true;
  options.voxel.enabled = true;
  options.voxel.leaf_size = 0.003;
  PreprocessReport report;
  const PointSet first = Preprocess(scene.cloud, {}, scene.view.intrinsics, options, &report);
  EXPECT_TRUE(report.mls.applied);
  ASSERT_GT(first.size(), 1000u);
  PointSet a, b;
  std::thread ta([&] {
    for (int i = 0; i < 2; ++i) a = Preprocess(scene.cloud, {}, scene.view.intrinsics, options);
  });
  std::thread tb([&] {
    for (int i = 0; i < 2; ++i) b = Preprocess(scene.cloud, {}, scene.view.intrinsics, options);
  });
  ta.join();
  tb.join();
  for (const PointSet* other : {&a, &b}) {
    EXPECT_EQ(other->xyz, first.xyz);
    EXPECT_EQ(other->rgb, first.rgb);
    EXPECT_EQ(other->normals, first.normals);
  }
}

TEST(PreprocessOptions, ReadFromAConfigWithKeyPathsInErrors) {
  Document document;
  document.path = "experiment.json";
  document.root = nlohmann::json::parse(R"({
    "segmentation": {"enabled": true, "plane": {"distance_threshold": 0.02},
                     "clustering": {"select": "nearest_image_centre"}},
    "normals": {"radius": 0.015},
    "mls": {"enabled": true, "method": "voxel_grid_dilation"}
  })");
  const auto options = ReadOptions<PreprocessOptions>(document);
  EXPECT_TRUE(options.segmentation.enabled);
  EXPECT_EQ(options.segmentation.plane.distance_threshold, 0.02);
  EXPECT_EQ(options.segmentation.clustering.select, ClusteringOptions::Select::kNearestImageCentre);
  EXPECT_EQ(options.normals.radius, 0.015);
  EXPECT_EQ(options.mls.method, MlsOptions::Method::kVoxelGridDilation);
  EXPECT_FALSE(options.voxel.enabled);

  document.root = nlohmann::json::parse(R"({"normals": {"max_window": 0}})");
  try {
    ReadOptions<PreprocessOptions>(document);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("normals.max_window"), std::string::npos) << e.what();
  }
  document.root = nlohmann::json::parse(R"({"mls": {"upsample": true}})");
  EXPECT_THROW(ReadOptions<PreprocessOptions>(document), InputError);

  PreprocessOptions bad;
  bad.voxel.leaf_size = -1;
  try {
    bad.Check();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "voxel.leaf_size");
  }
  EXPECT_NO_THROW(PreprocessOptions{}.Check());

  bool documented = false;
  for (const FieldDoc& row : DocumentOptions<PreprocessOptions>("preprocess")) {
    EXPECT_FALSE(row.doc.empty()) << row.key;
    documented |= row.key == "preprocess.mls.min_spacing";
  }
  EXPECT_TRUE(documented);
}

}  // namespace
}  // namespace evalrun
