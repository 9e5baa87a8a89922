#include "preprocess/backproject.h"

#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "render/renderer.h"
#include "render/test_objects.h"

namespace evalrun {
namespace {

// A 6x4 view with intrinsics fx = 2, fy = 4, cx = 2.5, cy = 1.5 and depth in three pixels.
RenderedView SmallView() {
  RenderedView view;
  view.intrinsics.width = 6;
  view.intrinsics.height = 4;
  view.intrinsics.fx = 2;
  view.intrinsics.fy = 4;
  view.intrinsics.cx = 2.5;
  view.intrinsics.cy = 1.5;
  view.rgb.assign(6 * 4 * 3, 0);
  view.depth.assign(6 * 4, 0.0f);
  view.mask.assign(6 * 4, 0);
  const auto set = [&](int x, int y, float z, Rgb8 c) {
    const size_t i = static_cast<size_t>(y) * 6 + x;
    view.depth[i] = z;
    view.mask[i] = 255;
    std::copy(c.begin(), c.end(), view.rgb.begin() + 3 * i);
  };
  set(1, 1, 2.0f, {10, 20, 30});
  set(4, 2, 0.5f, {200, 100, 0});
  set(2, 2, 1.0f, {1, 2, 3});
  view.x_begin = 1;
  view.x_end = 5;
  view.y_begin = 1;
  view.y_end = 3;
  return view;
}

TEST(BackProject, MetricPointsWhereDepthNanElsewhere) {
  const RenderedView view = SmallView();
  const Cloud cloud = BackProject(view);
  ASSERT_EQ(cloud.width, 6);
  ASSERT_EQ(cloud.height, 4);
  ASSERT_EQ(cloud.size(), 24u);
  EXPECT_EQ(cloud.valid_count, 3u);
  EXPECT_EQ(cloud.valid_count, view.CountMaskPixels());
  size_t valid = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (view.depth[i] > 0) {
      ++valid;
      EXPECT_TRUE(cloud.IsValid(i));
    } else {
      EXPECT_FALSE(cloud.IsValid(i));
      EXPECT_TRUE(std::isnan(cloud.xyz[i].x()) && std::isnan(cloud.xyz[i].y()));
      EXPECT_EQ(cloud.rgb[i], (Rgb8{0, 0, 0}));
    }
  }
  EXPECT_EQ(valid, 3u);
  // (u - cx) z / fx, (v - cy) z / fy, z.
  const Eigen::Vector3f& p = cloud.xyz[1 * 6 + 1];
  EXPECT_FLOAT_EQ(p.x(), (1 - 2.5f) * 2.0f / 2);
  EXPECT_FLOAT_EQ(p.y(), (1 - 1.5f) * 2.0f / 4);
  EXPECT_FLOAT_EQ(p.z(), 2.0f);
  const Eigen::Vector3f& q = cloud.xyz[2 * 6 + 4];
  EXPECT_FLOAT_EQ(q.x(), (4 - 2.5f) * 0.5f / 2);
  EXPECT_FLOAT_EQ(q.y(), (2 - 1.5f) * 0.5f / 4);
  EXPECT_EQ(cloud.rgb[2 * 6 + 4], (Rgb8{200, 100, 0}));
  EXPECT_EQ(cloud.x_begin, 1);
  EXPECT_EQ(cloud.x_end, 5);
  EXPECT_EQ(cloud.y_begin, 1);
  EXPECT_EQ(cloud.y_end, 3);
}

TEST(BackProject, ReusedCloudEqualsFreshCloud) {
  RenderedView first = SmallView();
  RenderedView second = SmallView();
  // The second view's only point lies outside the first one's rectangle, and vice versa.
  std::fill(second.depth.begin(), second.depth.end(), 0.0f);
  second.depth[3 * 6 + 5] = 3.0f;
  second.x_begin = 5;
  second.x_end = 6;
  second.y_begin = 3;
  second.y_end = 4;
  Cloud reused;
  BackProject(first, &reused);
  const Eigen::Vector3f* buffer = reused.xyz.data();
  BackProject(second, &reused);
  EXPECT_EQ(reused.xyz.data(), buffer);  // no reallocation
  const Cloud fresh = BackProject(second);
  EXPECT_EQ(reused.valid_count, 1u);
  for (size_t i = 0; i < fresh.size(); ++i) {
    EXPECT_EQ(reused.IsValid(i), fresh.IsValid(i)) << i;
    if (fresh.IsValid(i)) {
      EXPECT_EQ(reused.xyz[i], fresh.xyz[i]);
    }
    EXPECT_EQ(reused.rgb[i], fresh.rgb[i]);
  }
  // NaN depth (a perturbation may leave it) is no point either.
  first.depth[1 * 6 + 1] = std::nanf("");
  EXPECT_EQ(BackProject(first).valid_count, 2u);
}

TEST(BackProject, RenderedSphereCountMatchesMask) {
  const ObjectModel sphere = testing::MakeSphere(0.05, 64, 32, {200, 40, 30});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(sphere, Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.05, 0, 0.6)),
                   Lighting{}, &view);
  const Cloud cloud = BackProject(view);
  EXPECT_GT(cloud.valid_count, 5000u);
  EXPECT_EQ(cloud.valid_count, view.CountMaskPixels());
}

TEST(WritePcd, PclReadsTheValidPoints) {
  const RenderedView view = SmallView();
  const Cloud cloud = BackProject(view);
  const std::string path =
      (std::filesystem::temp_directory_path() / "evalrun_backproject_test.pcd").string();
  WritePcd(cloud, path);
  pcl::PointCloud<pcl::PointXYZRGB> loaded;
  ASSERT_EQ(pcl::io::loadPCDFile(path, loaded), 0);
  ASSERT_EQ(loaded.size(), cloud.valid_count);
  EXPECT_EQ(loaded.height, 1u);
  // Row-major order of the organized cloud: (1,1), (2,2), (4,2).
  const pcl::PointXYZRGB& a = loaded[0];
  EXPECT_FLOAT_EQ(a.z, 2.0f);
  EXPECT_FLOAT_EQ(a.x, cloud.xyz[1 * 6 + 1].x());
  EXPECT_EQ(a.r, 10);
  EXPECT_EQ(a.g, 20);
  EXPECT_EQ(a.b, 30);
  const pcl::PointXYZRGB& c = loaded[2];
  EXPECT_FLOAT_EQ(c.z, 0.5f);
  EXPECT_EQ(c.r, 200);
  EXPECT_EQ(c.g, 100);
  EXPECT_EQ(c.b, 0);
  std::filesystem::remove(path);

  // An empty cloud is a valid file too.
  RenderedView blank = SmallView();
  std::fill(blank.depth.begin(), blank.depth.end(), 0.0f);
  const Cloud empty = BackProject(blank);
  ASSERT_EQ(empty.valid_count, 0u);
  WritePcd(empty, path);
  pcl::PointCloud<pcl::PointXYZRGB> none;
  ASSERT_EQ(pcl::io::loadPCDFile(path, none), 0);
  EXPECT_EQ(none.size(), 0u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace evalrun
