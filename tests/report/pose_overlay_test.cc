#include "report/pose_overlay.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "config/check.h"
#include "report/summary_fixture.h"

namespace evalrun {
namespace {

using testing::ScratchFolder;

constexpr uint8_t kBackground = 40;

struct Image {
  Intrinsics k;
  std::vector<uint8_t> rgb;
  explicit Image(int w = 320, int h = 240) {
    k.width = w;
    k.height = h;
    k.fx = k.fy = 300;
    k.cx = (w - 1) / 2.0;
    k.cy = (h - 1) / 2.0;
    rgb.assign(static_cast<size_t>(w) * h * 3, kBackground);
  }
  const uint8_t* At(int x, int y) const { return &rgb[3 * (static_cast<size_t>(y) * k.width + x)]; }
  // The pixel is mostly `colour` (anti-aliased edges blend with the background).
  bool Is(int x, int y, const std::array<uint8_t, 3>& colour) const {
    const uint8_t* p = At(x, y);
    for (int c = 0; c < 3; ++c)
      if (std::abs(p[c] - colour[c]) > 60) return false;
    return true;
  }
  bool Untouched(int x, int y) const {
    const uint8_t* p = At(x, y);
    return p[0] == kBackground && p[1] == kBackground && p[2] == kBackground;
  }
  // Is() anywhere within `r` pixels of (x, y).
  bool Near(int x, int y, int r, const std::array<uint8_t, 3>& colour) const {
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (Is(x + dx, y + dy, colour)) return true;
    return false;
  }
};

// A flat square of side `side` metres in the model's xy-plane, centred at the origin, sampled
// every `step` metres: it faces a camera looking down the model's z.
std::vector<Eigen::Vector3f> Square(float side, float step) {
  std::vector<Eigen::Vector3f> points;
  const int n = static_cast<int>(side / step);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      points.emplace_back(-side / 2 + i * side / n, -side / 2 + j * side / n, 0.0f);
  return points;
}

OverlayPose SquareAt(const Eigen::Vector3d& t, const std::array<uint8_t, 3>& colour,
                     const std::string& label = "") {
  OverlayPose pose;
  pose.model_points = Square(0.2f, 0.004f);
  pose.cam_from_model.translation = t;
  pose.color = colour;
  pose.label = label;
  return pose;
}

const std::array<uint8_t, 3> kGreen{0, 255, 0};
const std::array<uint8_t, 3> kMagenta{255, 0, 255};

TEST(PoseOverlayTest, OutlineLiesOnTheProjectedBoundary) {
  Image image;
  // 0.2 m at 1 m with f = 300: 60 pixels wide, edges at cx +- 30.
  const std::vector<OverlayStatus> status =
      DrawPoseOverlay(image.k, {SquareAt({0, 0, 1}, kGreen)}, &image.rgb);
  ASSERT_EQ(status, std::vector<OverlayStatus>{OverlayStatus::kDrawn});
  const int cx = 160, cy = 120;
  EXPECT_TRUE(image.Near(cx + 30, cy + 15, 2, kGreen));  // right edge
  EXPECT_TRUE(image.Near(cx - 30, cy - 15, 2, kGreen));  // left edge
  EXPECT_TRUE(image.Near(cx + 15, cy - 30, 2, kGreen));  // top edge
  // Not filled: inside and well outside the square stay as they were.
  EXPECT_TRUE(image.Untouched(cx + 15, cy + 15));
  EXPECT_TRUE(image.Untouched(cx + 45, cy + 15));
  EXPECT_TRUE(image.Untouched(cx - 15, cy + 45));
  // Axes from the projected origin: radius = half the diagonal (0.1414 m), half of it 0.0707 m
  // = 21 pixels; x (red) to the right, y (green) down the image, z (blue) points at the camera
  // and projects to the origin.
  EXPECT_TRUE(image.Is(cx + 12, cy, {255, 0, 0}));
  EXPECT_TRUE(image.Is(cx, cy + 12, {0, 255, 0}));
  EXPECT_TRUE(image.Untouched(cx + 26, cy));  // the x axis ends near 21 pixels
}

TEST(PoseOverlayTest, ATurnedPoseMovesItsOutlineAndAxes) {
  Image image;
  OverlayPose pose = SquareAt({0.05, 0, 1}, kGreen);
  pose.cam_from_model.rotation = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).matrix();
  DrawPoseOverlay(image.k, {pose}, &image.rgb);
  // A diamond now: its corner on the x axis at 0.1414 m = 42 pixels right of the centre.
  const int ox = 160 + 15, oy = 120;
  EXPECT_TRUE(image.Near(ox + 42, oy, 3, kGreen));
  EXPECT_TRUE(image.Untouched(ox + 30, oy - 30));  // outside the diamond's edge
  // The x axis points down-right at 45 degrees.
  EXPECT_TRUE(image.Is(ox + 9, oy + 9, {255, 0, 0}));
}

TEST(PoseOverlayTest, EstimateAndGroundTruthInTheirColoursWithLabels) {
  Image image;
  const std::vector<OverlayStatus> status =
      DrawPoseOverlay(image.k,
                      {SquareAt({0, 0, 1}, kGreen, "ground truth"),
                       SquareAt({0.1, 0.05, 1.2}, kMagenta, "estimate vcsh")},
                      &image.rgb);
  EXPECT_EQ(status, (std::vector<OverlayStatus>{OverlayStatus::kDrawn, OverlayStatus::kDrawn}));
  // The estimate: centre (160 + 25, 120 + 12.5), 50 pixels wide.
  EXPECT_TRUE(image.Near(185 + 25, 132 + 10, 2, kMagenta));
  EXPECT_TRUE(image.Near(160 - 30, 120, 2, kGreen));
  // Labels sit above each outline: some label pixels in each colour above the squares.
  const auto count_above = [&](int top, const std::array<uint8_t, 3>& colour) {
    int n = 0;
    for (int y = 0; y < top; ++y)
      for (int x = 0; x < image.k.width; ++x) n += image.Is(x, y, colour);
    return n;
  };
  EXPECT_GT(count_above(120 - 30 - 4, kGreen), 20);
  EXPECT_GT(count_above(132 - 25 - 4, kMagenta), 20);
}

TEST(PoseOverlayTest, NothingIsDrawnBehindTheCameraOrOutsideTheImage) {
  Image image;
  const std::vector<uint8_t> before = image.rgb;
  OverlayPose behind = SquareAt({0, 0, -1}, kGreen);
  OverlayPose beside = SquareAt({5, 0, 1}, kGreen);
  OverlayPose empty;
  OverlayPose at_camera = SquareAt({0, 0, 0}, kGreen);  // z = 0 exactly: no division by zero
  const std::vector<OverlayStatus> status =
      DrawPoseOverlay(image.k, {behind, beside, empty, at_camera}, &image.rgb);
  EXPECT_EQ(status,
            (std::vector<OverlayStatus>{OverlayStatus::kBehindCamera, OverlayStatus::kOutsideImage,
                                        OverlayStatus::kNoPoints, OverlayStatus::kBehindCamera}));
  EXPECT_EQ(image.rgb, before);
  EXPECT_EQ(ToString(OverlayStatus::kBehindCamera), "behind the camera");
}

TEST(PoseOverlayTest, UndrawnPosesKeepTheirLabelInALegend) {
  Image image;
  // The ground truth is drawn; the estimate is behind the camera; a row without a pose.
  OverlayPose behind = SquareAt({0, 0, -1}, kMagenta, "estimate");
  OverlayPose none;
  none.color = {255, 140, 0};
  none.label = "vcsh: no_points";
  const std::vector<OverlayStatus> status =
      DrawPoseOverlay(image.k, {SquareAt({0, 0, 1}, kGreen, "truth"), behind, none}, &image.rgb);
  EXPECT_EQ(status, (std::vector<OverlayStatus>{OverlayStatus::kDrawn, OverlayStatus::kBehindCamera,
                                                OverlayStatus::kNoPoints}));
  // Legend lines in the top-left corner, one per undrawn pose, in their colours; nothing of
  // the estimate elsewhere.
  int magenta_legend = 0, orange_legend = 0, magenta_elsewhere = 0;
  for (int y = 0; y < image.k.height; ++y) {
    for (int x = 0; x < image.k.width; ++x) {
      const bool legend = y < 45;  // two lines of about 18 pixels
      if (image.Is(x, y, kMagenta)) (legend ? magenta_legend : magenta_elsewhere)++;
      if (legend && image.Is(x, y, {255, 140, 0})) ++orange_legend;
    }
  }
  EXPECT_GT(magenta_legend, 20);
  EXPECT_GT(orange_legend, 20);
  EXPECT_EQ(magenta_elsewhere, 0);
  // The legend stacks: the two lines do not share rows.
  int first_orange_row = image.k.height, last_magenta_row = -1;
  for (int y = 0; y < 45; ++y) {
    for (int x = 0; x < image.k.width; ++x) {
      if (image.Is(x, y, kMagenta)) last_magenta_row = std::max(last_magenta_row, y);
      if (image.Is(x, y, {255, 140, 0})) first_orange_row = std::min(first_orange_row, y);
    }
  }
  EXPECT_LT(last_magenta_row, first_orange_row);
}

TEST(PoseOverlayTest, APoseThroughTheCameraPlaneDrawsOnlyItsFrontPart) {
  Image image;
  // Turned 80 degrees about y and just in front of the camera: half the square is behind it,
  // the rest projects far across the image; clipping must keep coordinates sane.
  OverlayPose pose = SquareAt({0, 0, 0.02}, kGreen, "grazing");
  pose.cam_from_model.rotation = Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitY()).matrix();
  const std::vector<OverlayStatus> status = DrawPoseOverlay(image.k, {pose}, &image.rgb);
  EXPECT_EQ(status[0], OverlayStatus::kDrawn);
}

TEST(PoseOverlayTest, WritesAPngOfTheImageSizeInRgbOrder) {
  ScratchFolder folder;
  Image image(200, 150);
  const std::string path = folder.Path("overlays/view_0007.png");
  const std::vector<OverlayStatus> status =
      WritePoseOverlayPng(path, image.k, image.rgb, {SquareAt({0, 0, 1}, kGreen, "gt")});
  EXPECT_EQ(status[0], OverlayStatus::kDrawn);
  const cv::Mat png = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 200);
  EXPECT_EQ(png.rows, 150);
  EXPECT_EQ(png.channels(), 3);
  // The same picture DrawPoseOverlay makes, with red written as red (PNG is RGB, OpenCV BGR).
  Image drawn(200, 150);
  DrawPoseOverlay(drawn.k, {SquareAt({0, 0, 1}, kGreen, "gt")}, &drawn.rgb);
  int red = 0;
  for (int y = 0; y < 150; ++y) {
    for (int x = 0; x < 200; ++x) {
      const cv::Vec3b bgr = png.at<cv::Vec3b>(y, x);
      const uint8_t* rgb = drawn.At(x, y);
      ASSERT_EQ(bgr[2], rgb[0]) << x << "," << y;
      ASSERT_EQ(bgr[1], rgb[1]) << x << "," << y;
      ASSERT_EQ(bgr[0], rgb[2]) << x << "," << y;
      red += rgb[0] > 200 && rgb[1] < 60 && rgb[2] < 60;
    }
  }
  EXPECT_GT(red, 5);  // the x axis
  // The input image itself is left as it was.
  EXPECT_TRUE(image.Untouched(100 + 5, 75));
  // Written atomically: only the PNG in its folder.
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder.Path("overlays"))) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "view_0007.png");
  }
  EXPECT_EQ(files, 1u);
}

TEST(PoseOverlayTest, SparsePointsStillGiveOneClosedOutline) {
  // 10 mm spacing = 3 pixels at 1 m: the automatic close bridges the gaps, so the inside of
  // the square has no outline (one external contour, not one per point).
  Image image;
  OverlayPose pose = SquareAt({0, 0, 1}, kGreen);
  pose.model_points = Square(0.2f, 0.01f);
  PoseOverlayOptions options;
  options.draw_axes = false;
  DrawPoseOverlay(image.k, {pose}, &image.rgb, options);
  EXPECT_TRUE(image.Near(160 + 30, 120, 2, kGreen));
  for (int y = 120 - 20; y <= 120 + 20; ++y)
    for (int x = 160 - 20; x <= 160 + 20; ++x) ASSERT_TRUE(image.Untouched(x, y)) << x << "," << y;
}

TEST(PoseOverlayTest, BadOptionsAndImageSizesThrow) {
  Image image;
  PoseOverlayOptions options;
  options.close_radius_px = 200;
  EXPECT_THROW(DrawPoseOverlay(image.k, {}, &image.rgb, options), OptionError);
  options = {};
  options.min_depth = 0;
  EXPECT_THROW(options.Check(), OptionError);
  image.rgb.resize(10);
  EXPECT_THROW(DrawPoseOverlay(image.k, {}, &image.rgb), std::logic_error);
}

}  // namespace
}  // namespace evalrun
