#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "config/check.h"
#include "preprocess/backproject.h"
#include "preprocess/point_set.h"
#include "render/camera.h"

namespace evalrun {

// Surface normals. Organized clouds (one point per pixel) use integral images: the covariance
// of the points in a square pixel window around each pixel, in constant time per pixel
// whatever the window size. Unorganized point sets use PCA over a k-nearest or fixed-radius
// neighbourhood (PCL NormalEstimation). Either way the normal is the direction of least spread,
// turned towards the viewpoint, and a point that gets no normal is dropped, so the output is
// NaN-free.
struct NormalOptions {
  enum class Search { kKnn, kRadius };

  // Integral images: the window is the square whose half-side covers `radius` metres at the
  // pixel's depth (radius * fx / z pixels), clamped to [min_window, max_window] pixels, so a
  // far view is smoothed over the same surface patch as a near one. A plane fitted to a curved
  // patch tilts with the patch size: on a rendered 5 cm sphere the median error is 0.8 deg at
  // 5 mm and 2 deg at 1 cm. Noisy views want more (VOSCH used 2 cm).
  double radius = 0.005;
  int min_window = 1;
  int max_window = 12;
  // Neighbouring pixels whose depths differ by more than this fraction of the depth lie on
  // different surfaces (a depth discontinuity, as in PCL's max_depth_change_factor): windows
  // shrink so they never reach across one, and points on the edge itself use only their
  // depth-consistent 3x3 neighbours.
  double max_depth_change = 0.02;
  // Windows also shrink to stay inside the mask, so they stay centred on their point: a window
  // cut by the silhouette fits the surface beside the point, not at it (on a curved surface
  // that tilts the normal by several degrees). Off: larger, one-sided windows near borders,
  // which average more noise.
  bool symmetric_windows = true;

  // Unorganized point sets.
  Search search = Search::kKnn;
  int k = 20;
  double search_radius = 0.015;  // metres, for kRadius

  template <class V>
  void VisitFields(V& v) {
    v("radius", radius, "organized clouds: metres the integral-image window covers around a point");
    v("min_window", min_window, "organized clouds: smallest window half-side, pixels");
    v("max_window", max_window, "organized clouds: largest window half-side, pixels");
    v("max_depth_change", max_depth_change,
      "organized clouds: a depth step above this fraction of the depth is a discontinuity");
    v("symmetric_windows", symmetric_windows,
      "organized clouds: shrink windows at the mask border so they stay centred on the point");
    v("search", search, "unorganized points: neighbourhood by k nearest or by radius",
      {{"knn", Search::kKnn}, {"radius", Search::kRadius}});
    v("k", k, "unorganized points: neighbours for PCA (search = knn)");
    v("search_radius", search_radius, "unorganized points: neighbourhood radius, metres");
  }
  void Check() const {
    CheckPositive("radius", radius);
    CheckRange("min_window", min_window, 1, 64);
    CheckRange("max_window", max_window, min_window, 64);
    CheckPositive("max_depth_change", max_depth_change);
    CheckRange("k", k, 3, 1000);
    CheckPositive("search_radius", search_radius);
  }
};

// What a normal estimation did, for logs and tests.
struct NormalStats {
  size_t input_points = 0;
  size_t output_points = 0;
  size_t edge_points = 0;     // organized: estimated from depth-consistent neighbours only
  size_t dropped_points = 0;  // no normal (isolated, or neighbours on a line)
};

// The points of `cloud` where `mask` is non-zero (and the cloud has a point), with colours and
// integral-image normals, in pixel order, in the camera frame (viewpoint at the origin). Only
// masked points enter the windows: the normals of a segmented object do not depend on what is
// behind it, so a test view on a table and a training view without one agree. `intrinsics`
// are the cloud's (window sizes). An empty mask means every point. Throws OptionError for
// options that fail Check(). Re-entrant; scratch memory is per thread and reused.
PointSet ExtractPointsWithNormals(const Cloud& cloud, const std::vector<uint8_t>& mask,
                                  const Intrinsics& intrinsics, const NormalOptions& options,
                                  NormalStats* stats = nullptr);

// Replaces the normals of an unorganized point set by PCA normals over its own points (search
// by options.search), oriented towards points->viewpoint; drops points without one.
void EstimateNormals(const NormalOptions& options, PointSet* points, NormalStats* stats = nullptr);

// Flips every normal that faces away from `viewpoint`: n . (viewpoint - p) >= 0 after.
void OrientNormalsTowards(const Eigen::Vector3f& viewpoint, PointSet* points);

}  // namespace evalrun
