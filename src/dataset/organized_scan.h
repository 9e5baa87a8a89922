#pragma once

// Real depth-camera captures as test input: an organized scan (one point per pixel) read from
// an organized PCD file or from a depth PNG with its colour PNG and pinhole intrinsics.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"

namespace evalrun {

struct OrganizedScan {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> xyz;  // row-major, sensor frame, metres; NaN where no depth
  std::vector<Rgb8> rgb;             // row-major; empty when the file has no colour

  bool has_color() const { return !rgb.empty(); }
  size_t ValidCount() const;
};

// An organized PCD (HEIGHT > 1; any PCL encoding, binary_compressed too) with x y z and
// optionally rgb/rgba. Points with a non-finite or non-positive z have no depth. Throws
// InputError naming the file (not organized, no x y z, unreadable).
OrganizedScan LoadOrganizedPcd(const std::string& path);

// A 16-bit depth PNG (value * depth_unit_m = z in metres, 0 = no depth) back-projected through
// the pinhole (fx, fy, cx, cy), with the colour of an 8-bit RGB PNG of the same size when
// `rgb_path` is not empty. Throws InputError naming the file (unreadable, not 16-bit, sizes
// differ).
OrganizedScan LoadDepthPng(const std::string& depth_path, const std::string& rgb_path,
                           double depth_unit_m, double fx, double fy, double cx, double cy);

// The pinhole that projects an organized scan's points onto their pixels: u = fx x / z + cx,
// v = fy y / z + cy, fitted by least squares over the valid points (the PCD does not record
// its camera). `rms_px` is the reprojection error; a scan that is not a pinhole image (or has
// under 100 points) gives ok = false.
struct PinholeFit {
  bool ok = false;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double rms_px = 0;
};
PinholeFit FitPinhole(const OrganizedScan& scan);

}  // namespace evalrun
