#pragma once

#include <cmath>
#include <memory>

#include "config/check.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// Clustered VFH (Aldoma et al., ICCV-W 2011) through PCL's CVFHEstimation, 308 bins per smooth
// region: points above `curvature_threshold` (edges) are dropped, the rest grown into smooth
// regions, and a VFH is computed over the whole cloud from each region's centroid and mean
// normal. No region: one VFH of the whole cloud. No reference frames. Needs normals.
//
// PCL takes curvature from its normal estimation; an Observation carries normals only, so the
// surface variation is computed here over `curvature_radius`. The defaults are those of PCL's
// 3d_rec_framework (eps 0.13, curvature 0.035, 100 points, normalised bins) with PCL's own
// radii (3 x its 5 mm leaf).
struct CvfhOptions {
  double eps_angle = 0.13;
  double curvature_threshold = 0.035;
  double curvature_radius = 0.015;
  double cluster_tolerance = 0.015;
  double cluster_normal_radius = 0.015;
  int min_points = 100;
  bool normalize_bins = true;

  template <class V>
  void VisitFields(V& v) {
    v("eps_angle", eps_angle,
      "radians: neighbours whose normals differ by less grow one smooth region");
    v("curvature_threshold", curvature_threshold,
      "surface variation above which a point is an edge and left out of the regions");
    v("curvature_radius", curvature_radius, "metres: neighbourhood of the surface variation");
    v("cluster_tolerance", cluster_tolerance,
      "metres: neighbour distance when growing smooth regions");
    v("cluster_normal_radius", cluster_normal_radius,
      "metres: PCL re-estimates the smooth points' normals over this radius to grow regions");
    v("min_points", min_points, "smallest smooth region, points");
    v("normalize_bins", normalize_bins,
      "scale each part to sum 100, so views with different point counts compare");
  }
  void Check() const {
    CheckRange("eps_angle", eps_angle, 1e-6, M_PI);
    CheckRange("curvature_threshold", curvature_threshold, 0, 1);
    CheckRange("curvature_radius", curvature_radius, 1e-4, 10);
    CheckRange("cluster_tolerance", cluster_tolerance, 1e-4, 10);
    CheckRange("cluster_normal_radius", cluster_normal_radius, 1e-4, 10);
    CheckRange("min_points", min_points, 1, 1e9);
  }
};

std::unique_ptr<Descriptor> CreateCvfh(const CvfhOptions& options = {});

}  // namespace evalrun
