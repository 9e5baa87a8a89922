#include "report/pose_overlay.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <string_view>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "config/check.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

constexpr int kMaxCloseRadius = 48;
// The mask extends this far past every image edge, so a model cut by the image border gets its
// contour outside the picture instead of a line along the edge. Exceeds the largest close
// radius plus splat, so closing never reaches the mask's own edge inside the picture.
constexpr int kPad = 64;

cv::Scalar ToScalar(const std::array<uint8_t, 3>& rgb) {
  return cv::Scalar(rgb[0], rgb[1], rgb[2]);
}

// Pixel coordinates (OpenCV convention) of a camera-frame point with z > 0.
Eigen::Vector2d Project(const Intrinsics& k, const Eigen::Vector3d& x) {
  return {k.fx * x.x() / x.z() + k.cx, k.fy * x.y() / x.z() + k.cy};
}

// Rounded, and kept far inside int64 for cv::clipLine (a point just in front of the camera
// projects arbitrarily far away).
cv::Point2l ToPoint2l(const Eigen::Vector2d& p) {
  const auto clamp = [](double v) { return std::llround(std::clamp(v, -1e12, 1e12)); };
  return {clamp(p.x()), clamp(p.y())};
}

// The segment from `a` to `b` (camera frame) cut to z >= min_depth; false if nothing is left.
bool ClipToFront(double min_depth, Eigen::Vector3d* a, Eigen::Vector3d* b) {
  if (a->z() < min_depth && b->z() < min_depth) return false;
  if (a->z() < min_depth) std::swap(*a, *b);
  if (b->z() < min_depth) *b = *a + (*b - *a) * ((a->z() - min_depth) / (a->z() - b->z()));
  return true;
}

void DrawAxes(const OverlayPose& pose, double length, const Intrinsics& k,
              const PoseOverlayOptions& options, cv::Mat* image) {
  const Eigen::Vector3d origin = pose.cam_from_model.translation;
  if (origin.z() < options.min_depth || !(length > 0)) return;
  const cv::Scalar colours[3] = {cv::Scalar(255, 0, 0), cv::Scalar(0, 255, 0),
                                 cv::Scalar(0, 0, 255)};  // x red, y green, z blue (RGB)
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d a = origin;
    Eigen::Vector3d b = origin + length * pose.cam_from_model.rotation.col(axis);
    if (!ClipToFront(options.min_depth, &a, &b)) continue;
    cv::Point2l p = ToPoint2l(Project(k, a));
    cv::Point2l q = ToPoint2l(Project(k, b));
    if (!cv::clipLine(cv::Size2l(image->cols, image->rows), p, q)) continue;
    cv::line(*image, cv::Point(static_cast<int>(p.x), static_cast<int>(p.y)),
             cv::Point(static_cast<int>(q.x), static_cast<int>(q.y)), colours[axis],
             options.axis_px, cv::LINE_AA);
  }
}

// Puts `label` just above `target`, stacked further up past labels already placed (several
// hypotheses at one place stay readable); below `target` when the top of the image is reached.
void DrawLabel(const std::string& label, const cv::Rect& target, const cv::Scalar& colour,
               const PoseOverlayOptions& options, std::vector<cv::Rect>* placed, cv::Mat* image) {
  if (label.empty()) return;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thickness = 1;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(label, font, options.font_scale, thickness, &baseline);
  const int width = size.width + 2, height = size.height + baseline + 2;
  const int x = std::clamp(target.x, 0, std::max(0, image->cols - width));
  const auto first_overlap = [&](int top) {
    const cv::Rect box(x, top, width, height);
    return std::find_if(placed->begin(), placed->end(),
                        [&](const cv::Rect& r) { return (r & box).area() > 0; });
  };
  int top = target.y - height - 2;
  for (auto hit = first_overlap(top); top >= 0 && hit != placed->end(); hit = first_overlap(top))
    top = hit->y - height - 1;
  if (top < 0) {  // no room above: below the target, stacked downwards
    top = target.y + target.height + 2;
    for (auto hit = first_overlap(top); hit != placed->end(); hit = first_overlap(top))
      top = hit->y + hit->height + 1;
    top = std::clamp(top, 0, std::max(0, image->rows - height));
  }
  placed->emplace_back(x, top, width, height);
  const cv::Point origin(x + 1, top + size.height + 1);
  // A dark rim keeps the text readable on any background.
  cv::putText(*image, label, origin, font, options.font_scale, cv::Scalar(0, 0, 0), thickness + 2,
              cv::LINE_AA);
  cv::putText(*image, label, origin, font, options.font_scale, colour, thickness, cv::LINE_AA);
}

OverlayStatus DrawOne(const OverlayPose& pose, const Intrinsics& k,
                      const PoseOverlayOptions& options, std::vector<cv::Rect>* labels,
                      cv::Mat* image) {
  if (pose.model_points.empty()) return OverlayStatus::kNoPoints;
  const int w = image->cols, h = image->rows;

  // Project; keep the points in front that land on the padded mask.
  std::vector<cv::Point> pixels;
  bool any_in_front = false, any_inside = false;
  Eigen::AlignedBox3f model_box;
  for (const Eigen::Vector3f& p : pose.model_points) {
    model_box.extend(p);
    const Eigen::Vector3d x = pose.cam_from_model * p.cast<double>();
    if (!(x.z() >= options.min_depth)) continue;
    any_in_front = true;
    const Eigen::Vector2d uv = Project(k, x);
    if (!(uv.x() > -kPad && uv.x() < w + kPad - 1 && uv.y() > -kPad && uv.y() < h + kPad - 1))
      continue;
    const cv::Point pixel(static_cast<int>(std::lround(uv.x())),
                          static_cast<int>(std::lround(uv.y())));
    any_inside |= pixel.x >= 0 && pixel.x < w && pixel.y >= 0 && pixel.y < h;
    pixels.emplace_back(pixel.x + kPad, pixel.y + kPad);
  }
  if (!any_in_front) return OverlayStatus::kBehindCamera;
  if (!any_inside) return OverlayStatus::kOutsideImage;

  // Gaps between splats are about the mean spacing of the projected points: sqrt(area / n)
  // over their bounding box (an overestimate, so gaps close; 1.5 for the uneven sampling).
  int close_radius = options.close_radius_px;
  if (close_radius == 0) {
    const cv::Rect bounds = cv::boundingRect(pixels);
    const double spacing = std::sqrt(static_cast<double>(bounds.area() + 1) / pixels.size());
    close_radius = std::clamp(static_cast<int>(std::ceil(1.5 * spacing)), 1, kMaxCloseRadius);
  }

  cv::Mat mask = cv::Mat::zeros(h + 2 * kPad, w + 2 * kPad, CV_8UC1);
  for (const cv::Point& pixel : pixels) {
    if (options.splat_radius_px == 0) {
      mask.at<uint8_t>(pixel) = 255;
    } else {
      cv::circle(mask, pixel, options.splat_radius_px, cv::Scalar(255), cv::FILLED);
    }
  }
  // Closed only around the points (a large kernel over the whole padded image costs ~100 ms);
  // the margin holds everything the dilation can reach.
  const int margin = close_radius + options.splat_radius_px + 2;
  const cv::Rect roi =
      (cv::boundingRect(pixels) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
      cv::Rect(0, 0, mask.cols, mask.rows);
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * close_radius + 1, 2 * close_radius + 1));
  cv::Mat region = mask(roi);
  cv::morphologyEx(region, region, cv::MORPH_CLOSE, kernel, cv::Point(-1, -1), 1,
                   cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, cv::morphologyDefaultBorderValue());

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const cv::Scalar colour = ToScalar(pose.color);
  cv::drawContours(*image, contours, -1, colour, options.outline_px, cv::LINE_AA, cv::noArray(),
                   INT_MAX, cv::Point(-kPad, -kPad));

  if (options.draw_axes) {
    const double radius = 0.5 * model_box.diagonal().norm();
    DrawAxes(pose, options.axis_fraction * radius, k, options, image);
  }

  cv::Rect silhouette;
  for (const auto& contour : contours) silhouette |= cv::boundingRect(contour);
  silhouette -= cv::Point(kPad, kPad);
  silhouette &= cv::Rect(0, 0, w, h);
  DrawLabel(pose.label, silhouette, colour, options, labels, image);
  return OverlayStatus::kDrawn;
}

}  // namespace

void PoseOverlayOptions::Check() const {
  CheckRange("outline_px", outline_px, 1, 64);
  CheckRange("splat_radius_px", splat_radius_px, 0, 8);
  CheckRange("close_radius_px", close_radius_px, 0, kMaxCloseRadius);
  CheckRange("axis_fraction", axis_fraction, 0, 10);
  CheckRange("axis_px", axis_px, 1, 64);
  CheckRange("font_scale", font_scale, 0.1, 10);
  CheckRange("min_depth", min_depth, 1e-6, 1e3);
}

std::string ToString(OverlayStatus status) {
  switch (status) {
    case OverlayStatus::kDrawn:
      return "drawn";
    case OverlayStatus::kNoPoints:
      return "no model points";
    case OverlayStatus::kBehindCamera:
      return "behind the camera";
    case OverlayStatus::kOutsideImage:
      return "outside the image";
  }
  return "unknown";
}

std::vector<OverlayStatus> DrawPoseOverlay(const Intrinsics& intrinsics,
                                           const std::vector<OverlayPose>& poses,
                                           std::vector<uint8_t>* rgb,
                                           const PoseOverlayOptions& options) {
  options.Check();
  const int w = intrinsics.width, h = intrinsics.height;
  EVALRUN_CHECK(w > 0 && h > 0 && rgb->size() == static_cast<size_t>(w) * h * 3,
                "pose overlay: the image is not intrinsics.width x height x 3 bytes");
  cv::Mat image(h, w, CV_8UC3, rgb->data());  // drawn in place, channels in RGB order
  std::vector<cv::Rect> labels;
  std::vector<OverlayStatus> statuses;
  for (const OverlayPose& pose : poses)
    statuses.push_back(DrawOne(pose, intrinsics, options, &labels, &image));
  // A pose with nothing to draw still says what it is (a row without an estimate, a pose
  // behind the camera), in a legend stacked down from the top-left corner.
  for (size_t i = 0; i < poses.size(); ++i) {
    if (statuses[i] == OverlayStatus::kDrawn || poses[i].label.empty()) continue;
    const std::string text = statuses[i] == OverlayStatus::kNoPoints
                                 ? poses[i].label
                                 : poses[i].label + " (" + ToString(statuses[i]) + ")";
    DrawLabel(text, cv::Rect(2, 0, 0, 0), ToScalar(poses[i].color), options, &labels, &image);
  }
  return statuses;
}

std::vector<OverlayStatus> WritePoseOverlayPng(const std::string& path,
                                               const Intrinsics& intrinsics,
                                               const std::vector<uint8_t>& rgb,
                                               const std::vector<OverlayPose>& poses,
                                               const PoseOverlayOptions& options) {
  std::vector<uint8_t> copy = rgb;
  const std::vector<OverlayStatus> statuses = DrawPoseOverlay(intrinsics, poses, &copy, options);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(intrinsics.height, intrinsics.width, CV_8UC3, copy.data()), bgr,
               cv::COLOR_RGB2BGR);
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", bgr, bytes)) throw InputError(path + ": cannot encode PNG");
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  return statuses;
}

std::vector<Eigen::Vector3f> OutlinePoints(const ObjectModel& object) {
  constexpr size_t kOutlinePoints = 6000;
  const std::vector<Eigen::Vector3f>& all = object.mesh.positions;
  const size_t stride = std::max<size_t>(1, all.size() / kOutlinePoints);
  std::vector<Eigen::Vector3f> points;
  for (size_t i = 0; i < all.size(); i += stride) points.push_back(all[i]);
  return points;
}

std::string SafeFileName(std::string name) {
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return name;
}

}  // namespace evalrun
