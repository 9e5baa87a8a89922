#include "preprocess/view_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "preprocess/backproject.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

std::string JoinPath(const std::string& folder, const std::string& name) {
  return folder.empty() ? name : folder + "/" + name;
}

void WritePng(const cv::Mat& image, const std::string& path) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(path + ": cannot encode PNG");
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

nlohmann::json ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void WriteViewFiles(const RenderedView& view, const Lighting& lighting, const std::string& folder) {
  const int w = view.width(), h = view.height();
  const size_t pixels = static_cast<size_t>(w) * h;
  EVALRUN_CHECK(
      view.rgb.size() == 3 * pixels && view.depth.size() == pixels && view.mask.size() == pixels,
      fmt::format("view buffers do not match its {}x{} intrinsics", w, h));

  // OpenCV writes BGR; the wrapped buffers are only read.
  cv::Mat rgb(h, w, CV_8UC3, const_cast<uint8_t*>(view.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  WritePng(bgr, JoinPath(folder, "rgb.png"));

  cv::Mat depth_mm(h, w, CV_16UC1);
  for (int y = 0; y < h; ++y) {
    const float* src = view.depth.data() + static_cast<size_t>(y) * w;
    uint16_t* dst = depth_mm.ptr<uint16_t>(y);
    for (int x = 0; x < w; ++x) {
      const float z = src[x];
      // No depth stays 0; anything beyond 65.535 m saturates rather than wrapping around.
      dst[x] = (z > 0.0f && std::isfinite(z))
                   ? static_cast<uint16_t>(std::min(65535.0, std::round(z * 1000.0)))
                   : 0;
    }
  }
  WritePng(depth_mm, JoinPath(folder, "depth.png"));

  WritePng(cv::Mat(h, w, CV_8UC1, const_cast<uint8_t*>(view.mask.data())),
           JoinPath(folder, "mask.png"));

  WritePcd(BackProject(view), JoinPath(folder, "cloud.pcd"));

  nlohmann::json json;
  json["width"] = w;
  json["height"] = h;
  const Eigen::Matrix3d k = view.intrinsics.K();
  json["K"] = {k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2)};
  json["cam_from_model"] = view.cam_from_model.ToRowMajor();
  json["object"] = view.object_id;
  json["covered"] = {view.x_begin, view.y_begin, view.x_end, view.y_end};
  json["depth_unit_m"] = 0.001;
  json["ambient"] = ToJson(lighting.ambient);
  nlohmann::json lights = nlohmann::json::array();
  for (const Light& light : lighting.lights) {
    lights.push_back({
        {"type", light.type == Light::Type::kDirectional ? "directional" : "point"},
        {"frame", light.frame == Light::Frame::kCamera ? "camera" : "model"},
        {"direction", ToJson(light.direction)},
        {"position", ToJson(light.position)},
        {"color", ToJson(light.color)},
        {"intensity", light.intensity},
    });
  }
  json["lights"] = lights;
  json["specular"] = lighting.specular;
  json["shininess"] = lighting.shininess;
  WriteFileAtomic(JoinPath(folder, "view.json"), json.dump(2) + "\n");
}

}  // namespace evalrun
