#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "preprocess/backproject.h"

namespace evalrun {

// Scene segmentation for views with a planar background, the VCSH paper's "planar background
// environment" (Wang et al. 2014, sec. 3.4): the largest plane is found by RANSAC and removed,
// and what is left is clustered by Euclidean distance; one cluster is the object.

// A plane n . x + offset = 0 in the camera frame with |n| = 1, oriented so the camera (the
// origin) is on its positive side: SignedDistance > 0 in front of the plane.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

// RANSAC for the dominant plane. Hypotheses are scored on a fixed random subsample of
// `sample_points` points, the winner is refined by least squares on every point within
// distance_threshold (twice), and the points then removed are those within a band of
// removal_sigmas robust standard deviations of the inlier residuals, clamped to
// [min_removal_band, distance_threshold]: a clean plane gives a thin band that spares the
// object's lowest points, a noisy one a wider band that still takes the whole table.
// The random draws come from an Rng seeded with `seed` alone (no global rand(), no clock), so
// a fit is reproducible and thread-safe. The plane is removed only when its inliers are at
// least min_inlier_fraction of the points (the VCSH experiments assume the table covers half
// the cloud); otherwise a large object face could be taken for the table.
struct PlaneOptions {
  bool enabled = true;
  double distance_threshold = 0.01;
  int max_iterations = 1000;
  double confidence = 0.999;
  int sample_points = 4000;
  double min_inlier_fraction = 0.25;
  double removal_sigmas = 3.0;
  double min_removal_band = 0.0005;
  bool remove_below = true;
  uint64_t seed = 1;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "remove the dominant plane (the table)");
    v("distance_threshold", distance_threshold, "RANSAC inlier distance, metres");
    v("max_iterations", max_iterations, "RANSAC hypotheses at most");
    v("confidence", confidence, "RANSAC stops early once it has this probability of success");
    v("sample_points", sample_points, "points each hypothesis is scored on");
    v("min_inlier_fraction", min_inlier_fraction,
      "the plane is removed only if it holds at least this fraction of the points");
    v("removal_sigmas", removal_sigmas,
      "points within this many robust standard deviations of the plane are removed");
    v("min_removal_band", min_removal_band, "the removal band is at least this wide, metres");
    v("remove_below", remove_below, "also remove points behind the plane (under the table)");
    v("seed", seed, "seed of the RANSAC draws");
  }
  void Check() const {
    CheckPositive("distance_threshold", distance_threshold);
    CheckRange("max_iterations", max_iterations, 1, 1e7);
    CheckRange("confidence", confidence, 0, 1 - 1e-12);
    CheckRange("sample_points", sample_points, 3, 1e8);
    CheckRange("min_inlier_fraction", min_inlier_fraction, 0, 1);
    CheckRange("removal_sigmas", removal_sigmas, 0, 100);
    CheckRange("min_removal_band", min_removal_band, 0, distance_threshold);
  }
};

struct PlaneFit {
  bool found = false;  // a plane with enough inliers
  Plane plane;
  size_t inliers = 0;       // points within distance_threshold of the refined plane
  double sigma = 0;         // robust standard deviation of their residuals, metres
  double removal_band = 0;  // half-width of the removed slab, metres
  int iterations = 0;       // hypotheses drawn
};

// The dominant plane of `points` (which must be finite). Needs at least 3 points.
PlaneFit FitDominantPlane(const std::vector<Eigen::Vector3f>& points, const PlaneOptions& options);

// Euclidean clustering on the image grid: 8-neighbouring pixels whose points are closer than
// `tolerance` are linked (the organized form of PCL's Euclidean cluster extraction, linear in
// the pixels). Clusters smaller than min_points are discarded; `select` picks the object.
struct ClusteringOptions {
  enum class Select { kLargest, kNearestImageCentre, kNearestCamera };
  double tolerance = 0.02;
  int min_points = 200;
  Select select = Select::kLargest;

  template <class V>
  void VisitFields(V& v) {
    v("tolerance", tolerance, "neighbouring points closer than this are linked, metres");
    v("min_points", min_points, "smaller clusters are discarded");
    v("select", select,
      "which cluster is the object: largest, nearest the image centre or nearest the camera",
      {{"largest", Select::kLargest},
       {"nearest_image_centre", Select::kNearestImageCentre},
       {"nearest_camera", Select::kNearestCamera}});
  }
  void Check() const {
    CheckPositive("tolerance", tolerance);
    CheckRange("min_points", min_points, 1, 1e9);
  }
};

struct SegmentationOptions {
  bool enabled = false;  // off: the view's own mask is the object
  PlaneOptions plane;
  ClusteringOptions clustering;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled, "segment the object from a planar background (plane + clusters)");
    v("plane", plane, "dominant plane removal");
    v("clustering", clustering, "Euclidean clustering of what is left");
  }
  void Check() const;
};

struct SceneSegmentation {
  static constexpr int32_t kNone = -1;   // no point, or in a discarded cluster
  static constexpr int32_t kPlane = -2;  // removed with the plane (or behind it)
  struct Cluster {
    size_t points = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();        // camera frame, metres
    Eigen::Vector2d pixel_centroid = Eigen::Vector2d::Zero();  // (x, y), pixels
  };

  std::vector<uint8_t> mask;      // per pixel: 255 on the selected cluster, else 0
  std::vector<int32_t> labels;    // per pixel: index into `clusters`, kNone or kPlane
  std::vector<Cluster> clusters;  // the kept clusters, largest first
  int selected = -1;              // index into `clusters`; -1 when none is left
  PlaneFit plane;
  size_t plane_points = 0;  // pixels labelled kPlane
};

// Segments an organized cloud. Deterministic and thread-safe.
SceneSegmentation SegmentScene(const Cloud& cloud, const SegmentationOptions& options);

}  // namespace evalrun
