#pragma once

#include <vector>

#include "geometry/pose.h"
#include "util/random.h"

namespace evalrun {

// A camera placed on a sphere around the model origin, looking at it. Azimuth is about the
// model's +z (up) axis from +x, elevation above the model's xy plane, roll turns the image
// about the optical axis. Radians and metres.
struct ViewPoint {
  double azimuth = 0;
  double elevation = 0;
  double distance = 0.8;
  double roll = 0;
};

// The camera pose for a view point: the camera looks at the model origin with the model's +z
// up in the image (image y points down), then rolls. Camera frame: x right, y down, z forward.
Pose CamFromModelForView(const ViewPoint& view);

// The VCSH paper's training grid: rings at elevations first, first+step, ... (count rings),
// azimuth every azimuth_step over the full circle, one radius. Defaults: 7 rings 10..70 deg,
// 2 deg azimuth, 0.8 m = 1,260 views.
struct GridViewOptions {
  double first_elevation_deg = 10;
  double elevation_step_deg = 10;
  int elevation_count = 7;
  double azimuth_step_deg = 2;
  double distance = 0.8;
};
std::vector<ViewPoint> GridViews(const GridViewOptions& options);

// `count` directions spread evenly over the whole sphere (golden-angle Fibonacci lattice),
// optionally only those with elevation >= min_elevation.
std::vector<ViewPoint> FibonacciViews(int count, double distance,
                                      double min_elevation_rad = -M_PI / 2);

// Uniform random views: azimuth, elevation (uniform in sin(elevation), i.e. area-uniform over
// the band), roll and distance uniform in their ranges. Radians and metres.
struct RandomViewRanges {
  double azimuth_min = 0, azimuth_max = 2 * M_PI;
  double elevation_min = 0, elevation_max = M_PI / 2;
  double roll_min = 0, roll_max = 0;
  double distance_min = 0.8, distance_max = 0.8;
};
std::vector<ViewPoint> RandomViews(int count, const RandomViewRanges& ranges, Rng& rng);

}  // namespace evalrun
