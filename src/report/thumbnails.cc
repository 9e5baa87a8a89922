#include "report/thumbnails.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

void CheckSize(size_t size, int width, int height, int channels, const char* what) {
  EVALRUN_CHECK(width > 0 && height > 0 &&
                    size == static_cast<size_t>(width) * static_cast<size_t>(height) *
                                static_cast<size_t>(channels),
                fmt::format("{} of {}x{} pixels", what, width, height));
}

// Cuts `crop` out of `full`, scales it to `max_width` (area averaging down: no aliasing of thin
// edges; nearest up: pixels stay pixels), encodes it as PNG and writes it atomically.
cv::Mat Scaled(const cv::Mat& full, const Crop& crop, int max_width) {
  const cv::Mat image =
      crop.width > 0 ? full(cv::Rect(crop.x, crop.y, crop.width, crop.height)) : full;
  cv::Mat scaled = image;
  if (max_width > 0 && image.cols != max_width) {
    const int height = std::max(1, image.rows * max_width / image.cols);
    cv::resize(image, scaled, cv::Size(max_width, height), 0, 0,
               image.cols > max_width ? cv::INTER_AREA : cv::INTER_NEAREST);
  }
  return scaled;
}

size_t WritePng(const std::string& path, const cv::Mat& image) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", image, png))
    throw InputError(path + ": could not encode the picture as PNG");
  WriteFileAtomic(path, std::string(png.begin(), png.end()));
  return png.size();
}

size_t WriteScaled(const std::string& path, const cv::Mat& full, const Crop& crop, int max_width) {
  return WritePng(path, Scaled(full, crop, max_width));
}

// BGR: near red, far blue over [near, far] (OpenCV's turbo map reversed), no depth black.
cv::Mat DepthColours(int width, int height, const std::vector<float>& depth, float near,
                     float far) {
  cv::Mat levels(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float d =
          depth[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
      const float t = std::clamp((d - near) / (far - near), 0.0f, 1.0f);
      levels.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * (1 - t)));
    }
  cv::Mat colours;
  cv::applyColorMap(levels, colours, cv::COLORMAP_TURBO);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float d =
          depth[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
      if (!(std::isfinite(d) && d > 0)) colours.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
    }
  return colours;
}

}  // namespace

Crop CropAround(int x_begin, int x_end, int y_begin, int y_end, int width, int height) {
  if (x_end <= x_begin || y_end <= y_begin || width <= 0 || height <= 0) return {};
  // Twice the object's size, at least a quarter of the image, in the image's aspect.
  const double aspect = static_cast<double>(width) / height;
  double w = std::max({2.0 * (x_end - x_begin), 2.0 * (y_end - y_begin) * aspect, width / 4.0});
  w = std::min(w, static_cast<double>(width));
  double h = std::min(w / aspect, static_cast<double>(height));
  w = h * aspect;
  const double cx = 0.5 * (x_begin + x_end), cy = 0.5 * (y_begin + y_end);
  Crop crop;
  crop.width = std::max(1, static_cast<int>(w));
  crop.height = std::max(1, static_cast<int>(h));
  crop.x = std::clamp(static_cast<int>(cx - w / 2), 0, width - crop.width);
  crop.y = std::clamp(static_cast<int>(cy - h / 2), 0, height - crop.height);
  return crop;
}

size_t WriteRgbThumbnail(const std::string& path, int width, int height,
                         const std::vector<uint8_t>& rgb, const Crop& crop, int max_width) {
  CheckSize(rgb.size(), width, height, 3, "an RGB image");
  const cv::Mat view(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return WriteScaled(path, bgr, crop, max_width);
}

size_t WriteMaskThumbnail(const std::string& path, int width, int height,
                          const std::vector<uint8_t>& mask, const Crop& crop, int max_width) {
  CheckSize(mask.size(), width, height, 1, "a mask");
  return WriteScaled(path, cv::Mat(height, width, CV_8UC1, const_cast<uint8_t*>(mask.data())), crop,
                     max_width);
}

size_t WriteDepthThumbnail(const std::string& path, int width, int height,
                           const std::vector<float>& depth, const Crop& crop, int max_width) {
  CheckSize(depth.size(), width, height, 1, "a depth image");
  std::vector<float> valid;
  for (float d : depth)
    if (std::isfinite(d) && d > 0) valid.push_back(d);
  float near = 0, far = 1;
  if (!valid.empty()) {
    std::sort(valid.begin(), valid.end());
    near = valid[valid.size() * 2 / 100];
    far = valid[std::min(valid.size() - 1, valid.size() * 98 / 100)];
    if (far <= near) far = near + 0.001f;
  }
  return WriteScaled(path, DepthColours(width, height, depth, near, far), crop, max_width);
}

size_t WriteContactSheet(const std::string& path, const ContactSheet& sheet) {
  EVALRUN_CHECK(sheet.cell_width > 0 && sheet.width > 0 && sheet.height > 0, "a contact sheet");
  const int cell_w = sheet.cell_width;
  const int crop_w = sheet.crop.width > 0 ? sheet.crop.width : sheet.width;
  const int crop_h = sheet.crop.width > 0 ? sheet.crop.height : sheet.height;
  const int cell_h = std::max(1, crop_h * cell_w / crop_w);
  constexpr int kLabel = 150, kHeader = 24, kGap = 4;
  const int columns = static_cast<int>(sheet.column_labels.size());
  const int rows = static_cast<int>(sheet.cells.size());
  cv::Mat canvas(kHeader + rows * (2 * cell_h + kGap), kLabel + columns * (cell_w + kGap), CV_8UC3,
                 cv::Scalar(255, 255, 255));
  const auto text = [&](const std::string& label, int x, int y) {
    cv::putText(canvas, label, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  };
  for (int c = 0; c < columns; ++c)
    text(sheet.column_labels[static_cast<size_t>(c)], kLabel + c * (cell_w + kGap) + 4, 17);
  for (int r = 0; r < rows; ++r) {
    const int top = kHeader + r * (2 * cell_h + kGap);
    text(r < static_cast<int>(sheet.row_labels.size()) ? sheet.row_labels[static_cast<size_t>(r)]
                                                       : "",
         4, top + cell_h + 5);
    const auto& cells = sheet.cells[static_cast<size_t>(r)];
    for (int c = 0; c < columns && c < static_cast<int>(cells.size()); ++c) {
      const ContactSheet::Cell& cell = cells[static_cast<size_t>(c)];
      CheckSize(cell.rgb->size(), sheet.width, sheet.height, 3, "an RGB image");
      CheckSize(cell.depth->size(), sheet.width, sheet.height, 1, "a depth image");
      cv::Mat bgr;
      cv::cvtColor(
          cv::Mat(sheet.height, sheet.width, CV_8UC3, const_cast<uint8_t*>(cell.rgb->data())), bgr,
          cv::COLOR_RGB2BGR);
      const cv::Mat colour = Scaled(bgr, sheet.crop, cell_w);
      const cv::Mat depth =
          Scaled(DepthColours(sheet.width, sheet.height, *cell.depth, sheet.near_m, sheet.far_m),
                 sheet.crop, cell_w);
      const int left = kLabel + c * (cell_w + kGap);
      const int h = std::min({colour.rows, depth.rows, cell_h});
      colour(cv::Rect(0, 0, cell_w, h)).copyTo(canvas(cv::Rect(left, top, cell_w, h)));
      depth(cv::Rect(0, 0, cell_w, h)).copyTo(canvas(cv::Rect(left, top + cell_h, cell_w, h)));
    }
  }
  return WritePng(path, canvas);
}

}  // namespace evalrun
