#include "preprocess/view_io.h"

#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/files.h"

namespace evalrun {
namespace {

TEST(WriteViewFiles, WritesImagesCloudAndMetadata) {
  const ObjectModel cube = testing::MakeCube(0.1, {200, 40, 30});
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Pose cam_from_model(
      Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
      Eigen::Vector3d(0.02, -0.01, 0.7));
  Lighting lighting;
  Light lamp;
  lamp.type = Light::Type::kPoint;
  lamp.frame = Light::Frame::kModel;
  lamp.position = Eigen::Vector3d(0.1, 0.2, 0.3);
  lamp.color = Eigen::Vector3d(1, 0.5, 0.25);
  lamp.intensity = 0.4;
  lighting.lights.push_back(lamp);
  RenderedView view;
  renderer->Render(cube, cam_from_model, lighting, &view);

  const std::string folder =
      (std::filesystem::temp_directory_path() / "evalrun_view_io_test" / "view_0007").string();
  std::filesystem::remove_all(folder);
  WriteViewFiles(view, lighting, folder);

  const cv::Mat bgr = cv::imread(folder + "/rgb.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  ASSERT_EQ(bgr.cols, 640);
  ASSERT_EQ(bgr.rows, 480);
  const cv::Mat depth = cv::imread(folder + "/depth.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  const cv::Mat mask = cv::imread(folder + "/mask.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  size_t mismatches = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      const size_t i = static_cast<size_t>(y) * 640 + x;
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      mismatches +=
          c[2] != view.rgb[3 * i] || c[1] != view.rgb[3 * i + 1] || c[0] != view.rgb[3 * i + 2];
      mismatches += depth.at<uint16_t>(y, x) != std::lround(view.depth[i] * 1000.0);
      mismatches += mask.at<uint8_t>(y, x) != view.mask[i];
    }
  }
  EXPECT_EQ(mismatches, 0u);

  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(folder + "/cloud.pcd", cloud), 0);
  EXPECT_EQ(cloud.size(), view.CountMaskPixels());

  const nlohmann::json json = nlohmann::json::parse(ReadFile(folder + "/view.json"));
  EXPECT_EQ(json.at("width"), 640);
  EXPECT_EQ(json.at("height"), 480);
  ASSERT_EQ(json.at("K").size(), 9u);
  EXPECT_EQ(json.at("K")[0], 525.0);
  EXPECT_EQ(json.at("K")[2], 319.5);
  EXPECT_EQ(json.at("K")[5], 239.5);
  EXPECT_EQ(json.at("K")[8], 1.0);
  ASSERT_EQ(json.at("cam_from_model").size(), 16u);
  const Eigen::Matrix4d m = cam_from_model.ToMatrix();
  for (int k = 0; k < 16; ++k) EXPECT_DOUBLE_EQ(json.at("cam_from_model")[k], m(k / 4, k % 4));
  EXPECT_EQ(json.at("object"), "cube");
  EXPECT_EQ(json.at("depth_unit_m"), 0.001);
  ASSERT_EQ(json.at("lights").size(), 2u);
  EXPECT_EQ(json.at("lights")[0].at("type"), "directional");
  EXPECT_EQ(json.at("lights")[0].at("frame"), "camera");
  EXPECT_EQ(json.at("lights")[1].at("type"), "point");
  EXPECT_EQ(json.at("lights")[1].at("frame"), "model");
  EXPECT_EQ(json.at("lights")[1].at("position")[2], 0.3);
  EXPECT_EQ(json.at("lights")[1].at("color")[1], 0.5);
  EXPECT_EQ(json.at("lights")[1].at("intensity"), 0.4);
  EXPECT_EQ(json.at("ambient")[0], 0.3);
  const auto covered = json.at("covered");
  EXPECT_EQ(covered[0], view.x_begin);
  EXPECT_EQ(covered[3], view.y_end);
  // Atomic writes leave no temporary files behind.
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 5u);
  std::filesystem::remove_all(std::filesystem::path(folder).parent_path());
}

}  // namespace
}  // namespace evalrun
