#pragma once

// Pose verification: how much of the observation the posed model explains.

#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include "config/fields.h"
#include "geometry/pose.h"
#include "pose/pose_model.h"
#include "pose/render_compare.h"
#include "preprocess/point_set.h"
#include "render/camera.h"

namespace evalrun {

// The "verify" config block.
struct VerifyOptions {
  bool enabled = true;
  double inlier_distance_mm = 5;
  double min_inlier_fraction = 0;
  int max_points = 5000;
  RenderCompareOptions render_compare;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "compute the inlier fraction of every estimated pose");
    v("inlier_distance_mm", inlier_distance_mm,
      "an observed point within this of the posed model's surface points is an inlier (keep it "
      "above the model's point spacing)");
    v("min_inlier_fraction", min_inlier_fraction,
      "poses with a smaller inlier fraction are rejected; 0 records the fraction, never rejects");
    v("max_points", max_points, "observed points checked (an evenly strided subsample); 0: all");
    v("render_compare", render_compare,
      "render-and-compare verification of the final pose (photometric + geometric difference)");
  }
  void Check() const;
};

struct Verification {
  double inlier_fraction = std::numeric_limits<double>::quiet_NaN();  // NaN: not computed
  size_t inliers = 0;
  size_t points = 0;  // observed points checked
  bool accepted = true;
};

// The fraction of observed points (camera frame) within inlier_distance of the model's surface
// points placed at `cam_from_model`. Disabled or no observed points: NaN, accepted unless
// min_inlier_fraction > 0. Deterministic and thread-safe.
Verification VerifyPose(const PointSet& observed, const PoseModel& model,
                        const Pose& cam_from_model, const VerifyOptions& options);

// Free-space consistency of a posed model with a depth image (metric z per pixel, 0 = no
// reading): each model surface point that faces the camera (less obliquely than ~73 degrees)
// and projects into the image is
// supported when a pixel of its 3 x 3 neighbourhood has depth within `tolerance` (metres) of
// its own (silhouette rounding, edge dropout), occluded when its pixel shows something nearer
// (neutral: clutter, or the model itself for concave shapes), and violated otherwise (the sensor
// sees past where the model would be, or nothing at all). A pose that explains a small look-alike
// with part of a large model leaves the rest of the model floating in free space. Points whose
// depth is <= 0 are skipped.
struct DepthSupport {
  double fraction = std::numeric_limits<double>::quiet_NaN();  // supported / (supported +
                                                               // violated); higher is better
  size_t supported = 0, violated = 0, occluded = 0;
  size_t supported_in_region = 0;  // of `supported`, those inside DepthConsistency's region

  // The share of the supported points inside the region, in [0, 1] (NaN with none supported):
  // where the model is seen, is it seen as the object (its colour), or as another surface?
  double region_coverage() const {
    return supported == 0
               ? std::numeric_limits<double>::quiet_NaN()
               : static_cast<double>(supported_in_region) / static_cast<double>(supported);
  }
};
// With `in_region` (of a pixel index y * width + x; e.g. "the pixel has the object's colour"),
// also counts the supported points whose own pixel is in the region.
DepthSupport DepthConsistency(const std::vector<float>& depth, const Intrinsics& intrinsics,
                              const PoseModel& model, const Pose& cam_from_model, double tolerance,
                              const std::function<bool(size_t pixel)>& in_region = {});

}  // namespace evalrun
