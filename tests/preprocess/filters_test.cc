#include "preprocess/filters.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "util/random.h"

namespace evalrun {
namespace {

void Add(PointSet* points, const Eigen::Vector3f& p, Rgb8 color,
         const Eigen::Vector3f& n = Eigen::Vector3f(0, 0, -1)) {
  points->xyz.push_back(p);
  points->rgb.push_back(color);
  points->normals.push_back(n.normalized());
}

TEST(VoxelDownsample, AveragesPositionsColoursAndNormalsPerVoxel) {
  PointSet points;
  // Voxel (0, 0, 0) of side 1 cm: two points.
  Add(&points, {0.001f, 0.002f, 0.003f}, {10, 20, 30}, {0, 0, -1});
  Add(&points, {0.003f, 0.004f, 0.005f}, {20, 40, 61}, {0, 1, -1});
  // Voxel (-1, 0, 0): x just below zero.
  Add(&points, {-0.001f, 0.005f, 0.005f}, {200, 100, 0});
  // Voxel (0, 0, 2): three points.
  Add(&points, {0.001f, 0.001f, 0.021f}, {0, 0, 0});
  Add(&points, {0.002f, 0.001f, 0.022f}, {3, 3, 3});
  Add(&points, {0.003f, 0.001f, 0.023f}, {3, 3, 4});

  VoxelOptions options;
  options.leaf_size = 0.01;
  const PointSet out = VoxelDownsample(points, options);
  ASSERT_EQ(out.size(), 3u);
  ASSERT_TRUE(out.has_normals());
  ASSERT_EQ(out.rgb.size(), 3u);
  // Voxel order: (z, y, x) index, so (-1,0,0) before (0,0,0) before (0,0,2).
  EXPECT_TRUE(out.xyz[0].isApprox(Eigen::Vector3f(-0.001f, 0.005f, 0.005f)));
  EXPECT_EQ(out.rgb[0], (Rgb8{200, 100, 0}));
  EXPECT_TRUE(out.xyz[1].isApprox(Eigen::Vector3f(0.002f, 0.003f, 0.004f)));
  EXPECT_EQ(out.rgb[1], (Rgb8{15, 30, 46}));  // 45.5 rounds up
  EXPECT_TRUE(out.normals[1].isApprox(
      (Eigen::Vector3f(0, 0, -1) + Eigen::Vector3f(0, 1, -1).normalized()).normalized()));
  EXPECT_NEAR(out.normals[1].norm(), 1.0f, 1e-6f);
  EXPECT_TRUE(out.xyz[2].isApprox(Eigen::Vector3f(0.002f, 0.001f, 0.022f)));
  EXPECT_EQ(out.rgb[2], (Rgb8{2, 2, 2}));  // (0+3+3)/3, (0+3+4)/3 = 2.33
}

TEST(VoxelDownsample, OutputDoesNotDependOnInputOrder) {
  Rng rng(3);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  PointSet points;
  for (int i = 0; i < 5000; ++i) {
    Add(&points, {u(rng), u(rng), 1.0f + u(rng)},
        {static_cast<uint8_t>(i % 251), static_cast<uint8_t>(i % 13), 7}, {u(rng), u(rng), -1});
  }
  std::vector<uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  const PointSet shuffled = SelectPoints(points, order);
  VoxelOptions options;
  options.leaf_size = 0.02;
  const PointSet a = VoxelDownsample(points, options);
  const PointSet b = VoxelDownsample(shuffled, options);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_LT(a.size(), 1001u);  // at most 10^3 voxels in the 20 cm cube
  EXPECT_GT(a.size(), 900u);
  EXPECT_EQ(a.rgb, b.rgb);
  for (size_t i = 0; i < a.size(); ++i) {
    // Sums in a different order: equal to rounding.
    EXPECT_LT((a.xyz[i] - b.xyz[i]).norm(), 1e-6f);
    EXPECT_LT((a.normals[i] - b.normals[i]).norm(), 1e-5f);
  }
}

TEST(VoxelDownsample, KeepsPointsWithoutColoursOrNormals) {
  PointSet points;
  points.xyz = {{0, 0, 1}, {0.001f, 0, 1}, {0.5f, 0, 1}};
  VoxelOptions options;
  options.leaf_size = 0.01;
  const PointSet out = VoxelDownsample(points, options);
  EXPECT_EQ(out.size(), 2u);
  EXPECT_TRUE(out.rgb.empty());
  EXPECT_TRUE(out.normals.empty());
}

// A 40 x 40 grid of 2 mm spacing (a flat patch at 1 m) with flying pixels around it.
PointSet PatchWithOutliers(size_t* outliers) {
  PointSet points;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) {
      Add(&points, {0.002f * x, 0.002f * y, 1.0f}, {100, 100, 100});
    }
  }
  const std::vector<Eigen::Vector3f> far = {{0.04f, 0.04f, 0.94f},
                                            {-0.03f, 0.01f, 1.02f},
                                            {0.02f, 0.12f, 1.0f},
                                            {0.1f, 0.1f, 1.1f},
                                            {0.0f, -0.05f, 0.97f}};
  for (const Eigen::Vector3f& p : far) Add(&points, p, {255, 0, 0});
  *outliers = far.size();
  return points;
}

TEST(StatisticalOutliers, RemovesFlyingPixelsAndKeepsThePatch) {
  size_t outliers = 0;
  const PointSet points = PatchWithOutliers(&outliers);
  OutlierOptions options;
  options.enabled = true;
  const PointSet out = RemoveStatisticalOutliers(points, options);
  size_t red = 0;
  for (const Rgb8& c : out.rgb) red += c[0] == 255;
  EXPECT_EQ(red, 0u);
  EXPECT_GE(out.size(), (points.size() - outliers) * 97 / 100);
  ASSERT_TRUE(out.has_normals());
  // Kept in order: the indices are ascending.
  const std::vector<uint32_t> kept = StatisticalInliers(points.xyz, options);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_EQ(kept.size(), out.size());
}

TEST(StatisticalOutliers, TooFewPointsAreKept) {
  PointSet points;
  for (int i = 0; i < 5; ++i) Add(&points, {0.1f * i, 0, 1}, {1, 2, 3});
  OutlierOptions options;
  options.mean_k = 10;
  EXPECT_EQ(RemoveStatisticalOutliers(points, options).size(), 5u);
}

// Clusters of `count` points on a 2 mm grid, `spacing` apart along x.
PointSet Clusters(const std::vector<int>& counts) {
  PointSet points;
  for (size_t c = 0; c < counts.size(); ++c) {
    for (int i = 0; i < counts[c]; ++i) {
      Add(&points, {0.1f * c + 0.002f * (i % 10), 0.002f * (i / 10), 1.0f},
          {static_cast<uint8_t>(c), 0, 0});
    }
  }
  return points;
}

TEST(SmallClusters, DropsSmallClustersByCountAndExtent) {
  const PointSet points = Clusters({500, 30, 100});
  ClusterFilterOptions options;
  options.enabled = true;
  options.tolerance = 0.005;
  options.min_points = 50;
  const std::vector<std::vector<uint32_t>> clusters = EuclideanClusters(points.xyz, 0.005);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[0].size(), 500u);
  EXPECT_EQ(clusters[1].size(), 100u);
  EXPECT_EQ(clusters[2].size(), 30u);

  PointSet out = RemoveSmallClusters(points, options);
  EXPECT_EQ(out.size(), 600u);
  size_t middle = 0;
  for (const Rgb8& c : out.rgb) middle += c[0] == 1;
  EXPECT_EQ(middle, 0u);

  // The 100-point cluster spans 18 x 18 mm (diagonal 25 mm), the 500-point one 18 x 98 mm.
  options.min_extent = 0.05;
  EXPECT_EQ(RemoveSmallClusters(points, options).size(), 500u);
  options.min_extent = 0;
  options.keep_largest_only = true;
  out = RemoveSmallClusters(points, options);
  EXPECT_EQ(out.size(), 500u);
  for (const Rgb8& c : out.rgb) EXPECT_EQ(c[0], 0);
}

TEST(FilterOptions, ChecksNameTheKey) {
  VoxelOptions voxel;
  voxel.leaf_size = 0;
  EXPECT_THROW(voxel.Check(), OptionError);
  OutlierOptions outliers;
  outliers.mean_k = 0;
  EXPECT_THROW(outliers.Check(), OptionError);
  ClusterFilterOptions clusters;
  clusters.tolerance = -1;
  try {
    clusters.Check();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "tolerance");
  }
}

}  // namespace
}  // namespace evalrun
