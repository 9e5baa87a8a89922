// Depth + colour PNG pairs (OpenCV's codecs; kept out of every header).

#include <cmath>
#include <string>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dataset/image_size.h"
#include "dataset/organized_scan.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

cv::Mat Decode(const std::string& path, int flags) {
  const std::string bytes = ReadFile(path);  // the clear "cannot open" error
  CheckImageBeforeDecoding(bytes, path);
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode the image: " + e.what());
  }
  if (image.empty()) throw InputError(path + ": cannot decode the image (not a PNG?)");
  return image;
}

}  // namespace

OrganizedScan LoadDepthPng(const std::string& depth_path, const std::string& rgb_path,
                           double depth_unit_m, double fx, double fy, double cx, double cy) {
  const cv::Mat depth = Decode(depth_path, cv::IMREAD_ANYDEPTH);
  if (depth.type() != CV_16UC1)
    throw InputError(depth_path + ": expected a 16-bit single-channel depth PNG");
  if (!(depth_unit_m > 0 && fx > 0 && fy > 0))
    throw InputError(depth_path + ": expected a positive depth unit and focal lengths");
  OrganizedScan scan;
  scan.width = depth.cols;
  scan.height = depth.rows;
  scan.xyz.resize(static_cast<size_t>(depth.cols) * depth.rows);
  const float nan = std::nanf("");
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const uint16_t d = depth.at<uint16_t>(y, x);
      Eigen::Vector3f& p = scan.xyz[static_cast<size_t>(y) * depth.cols + x];
      if (d == 0) {
        p.setConstant(nan);
        continue;
      }
      const double z = d * depth_unit_m;
      p = Eigen::Vector3f(static_cast<float>((x - cx) * z / fx),
                          static_cast<float>((y - cy) * z / fy), static_cast<float>(z));
    }
  if (!rgb_path.empty()) {
    const cv::Mat bgr = Decode(rgb_path, cv::IMREAD_COLOR);
    if (bgr.cols != depth.cols || bgr.rows != depth.rows)
      throw InputError(fmt::format("{}: the colour image is {} x {}, its depth image {} x {}",
                                   rgb_path, bgr.cols, bgr.rows, depth.cols, depth.rows));
    scan.rgb.resize(scan.xyz.size());
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
        scan.rgb[static_cast<size_t>(y) * bgr.cols + x] = {c[2], c[1], c[0]};
      }
  }
  return scan;
}

}  // namespace evalrun
