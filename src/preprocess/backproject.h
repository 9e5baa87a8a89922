#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"
#include "render/renderer.h"

namespace evalrun {

// An organized coloured point cloud in the camera frame, metres: one point per pixel, row-major,
// NaN coordinates (and rgb 0) where the view has no depth.
struct Cloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> xyz;  // width * height
  std::vector<Rgb8> rgb;             // width * height
  size_t valid_count = 0;            // points with finite coordinates
  // Pixel rectangle [x_begin, x_end) x [y_begin, y_end) holding every valid point; outside it
  // every point is NaN with rgb 0. Code that edits a cloud in place must keep this true (making
  // points NaN is always fine), since the reusing BackProject clears only this rectangle.
  int x_begin = 0, x_end = 0, y_begin = 0, y_end = 0;

  size_t size() const { return xyz.size(); }
  bool IsValid(size_t index) const { return !std::isnan(xyz[index].z()); }
};

// Back-projects every pixel with depth > 0 through the view's intrinsics:
// (x, y, z) = ((u - cx) z / fx, (v - cy) z / fy, z), colour from the view's rgb. Reads only the
// view's covered rectangle, which by RenderedView's contract holds every pixel with depth.
Cloud BackProject(const RenderedView& view);

// The same into an existing cloud, reusing its buffers when the size matches (a full-size
// NaN fill would cost more than the back-projection itself).
void BackProject(const RenderedView& view, Cloud* cloud);

// Writes the valid points as an unorganized binary PCD v0.7 file with fields `x y z rgb`, rgb
// packed into a float the way PCL's PointXYZRGB stores it (0xAARRGGBB bits, alpha 255), so
// pcl::io::loadPCDFile and pcl_viewer read it. Atomic; throws InputError naming the path.
void WritePcd(const Cloud& cloud, const std::string& path);

}  // namespace evalrun
