#include "preprocess/backproject.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "util/error.h"
#include "util/files.h"

// Binary PCD holds the writer's in-memory layout; PCL reads it as little-endian.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "WritePcd assumes a little-endian host");

namespace evalrun {
namespace {

const Eigen::Vector3f kNoPoint = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());

void ClearRect(int x_begin, int x_end, int y_begin, int y_end, Cloud* cloud) {
  for (int y = y_begin; y < y_end; ++y) {
    const size_t row = static_cast<size_t>(y) * cloud->width;
    std::fill(cloud->xyz.begin() + row + x_begin, cloud->xyz.begin() + row + x_end, kNoPoint);
    std::fill(cloud->rgb.begin() + row + x_begin, cloud->rgb.begin() + row + x_end, Rgb8{0, 0, 0});
  }
}

}  // namespace

Cloud BackProject(const RenderedView& view) {
  Cloud cloud;
  BackProject(view, &cloud);
  return cloud;
}

void BackProject(const RenderedView& view, Cloud* cloud) {
  EVALRUN_CHECK(cloud != nullptr, "BackProject needs a cloud to fill");
  const int w = view.width(), h = view.height();
  const size_t pixels = static_cast<size_t>(w) * h;
  EVALRUN_CHECK(view.depth.size() == pixels && view.rgb.size() == 3 * pixels,
                fmt::format("view buffers do not match its {}x{} intrinsics", w, h));
  EVALRUN_CHECK(0 <= view.x_begin && view.x_begin <= view.x_end && view.x_end <= w &&
                    0 <= view.y_begin && view.y_begin <= view.y_end && view.y_end <= h,
                "view's covered rectangle lies outside the image");
  if (cloud->width == w && cloud->height == h && cloud->xyz.size() == pixels &&
      cloud->rgb.size() == pixels) {
    ClearRect(cloud->x_begin, cloud->x_end, cloud->y_begin, cloud->y_end, cloud);
  } else {
    cloud->width = w;
    cloud->height = h;
    cloud->xyz.assign(pixels, kNoPoint);
    cloud->rgb.assign(pixels, Rgb8{0, 0, 0});
  }

  const Intrinsics& k = view.intrinsics;
  const float inv_fx = static_cast<float>(1.0 / k.fx), inv_fy = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  size_t valid = 0;
  int x_begin = view.x_end, x_end = view.x_begin, y_begin = view.y_end, y_end = view.y_begin;
  for (int y = view.y_begin; y < view.y_end; ++y) {
    const size_t row = static_cast<size_t>(y) * w;
    const float* depth = view.depth.data() + row;
    const uint8_t* rgb = view.rgb.data() + 3 * row;
    Eigen::Vector3f* xyz = cloud->xyz.data() + row;
    Rgb8* colors = cloud->rgb.data() + row;
    const float ray_y = (static_cast<float>(y) - cy) * inv_fy;
    for (int x = view.x_begin; x < view.x_end; ++x) {
      const float z = depth[x];
      // !(z > 0) also rejects NaN depth, which a perturbation may leave behind.
      if (!(z > 0.0f) || !std::isfinite(z)) {
        xyz[x] = kNoPoint;
        colors[x] = Rgb8{0, 0, 0};
        continue;
      }
      xyz[x] = Eigen::Vector3f((static_cast<float>(x) - cx) * inv_fx * z, ray_y * z, z);
      colors[x] = Rgb8{rgb[3 * x], rgb[3 * x + 1], rgb[3 * x + 2]};
      ++valid;
      x_begin = std::min(x_begin, x);
      x_end = std::max(x_end, x + 1);
      y_begin = std::min(y_begin, y);
      y_end = y + 1;
    }
  }
  cloud->valid_count = valid;
  if (valid == 0) {
    cloud->x_begin = cloud->x_end = cloud->y_begin = cloud->y_end = 0;
  } else {
    cloud->x_begin = x_begin;
    cloud->x_end = x_end;
    cloud->y_begin = y_begin;
    cloud->y_end = y_end;
  }
}

void WritePcd(const Cloud& cloud, const std::string& path) {
  const size_t count = cloud.valid_count;
  std::string out = fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z rgb\n"
      "SIZE 4 4 4 4\n"
      "TYPE F F F F\n"
      "COUNT 1 1 1 1\n"
      "WIDTH {0}\n"
      "HEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS {0}\n"
      "DATA binary\n",
      count);
  const size_t header = out.size();
  out.resize(header + 16 * count);
  char* data = out.data() + header;
  size_t written = 0;
  for (int y = cloud.y_begin; y < cloud.y_end; ++y) {
    for (int x = cloud.x_begin; x < cloud.x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * cloud.width + x;
      if (!cloud.IsValid(i)) continue;
      EVALRUN_CHECK(written < count, "cloud has more valid points than valid_count says");
      const Rgb8& c = cloud.rgb[i];
      const uint32_t packed =
          0xff000000u | (uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | uint32_t{c[2]};
      std::memcpy(data, cloud.xyz[i].data(), 12);
      std::memcpy(data + 12, &packed, 4);
      data += 16;
      ++written;
    }
  }
  EVALRUN_CHECK(written == count,
                fmt::format("cloud says {} valid points but holds {}", count, written));
  WriteFileAtomic(path, out);
}

}  // namespace evalrun
