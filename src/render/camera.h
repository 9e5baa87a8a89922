#pragma once

#include <Eigen/Core>

#include "config/check.h"

namespace evalrun {

// Pinhole camera, OpenCV convention: pixel (u, v) has its centre at integer coordinates,
// u = fx * x / z + cx, v = fy * y / z + cy, x right, y down, z forward. Default: Kinect v1.
struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  template <class V>
  void VisitFields(V& v) {
    v("width", width, "image width, pixels");
    v("height", height, "image height, pixels");
    v("fx", fx, "focal length along x, pixels");
    v("fy", fy, "focal length along y, pixels");
    v("cx", cx, "principal point x, pixels (pixel centres at integers)");
    v("cy", cy, "principal point y, pixels");
  }
  void Check() const {
    CheckRange("width", width, 1, 16384);
    CheckRange("height", height, 1, 16384);
    CheckPositive("fx", fx);
    CheckPositive("fy", fy);
    CheckRange("cx", cx, -0.5, width - 0.5);
    CheckRange("cy", cy, -0.5, height - 0.5);
  }

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  bool operator==(const Intrinsics& o) const {
    return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx &&
           cy == o.cy;
  }
};

}  // namespace evalrun
