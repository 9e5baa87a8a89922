#pragma once

#include <memory>

#include "config/check.h"
#include "descriptors/cvfh.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// OUR-CVFH (Aldoma, Tombari, Rusu, Vincze, DAGM-OAGM 2012) through PCL's OURCVFHEstimation:
// CVFH's smooth regions (refined to the points near their mean normal), each with 1 to 4
// semi-global unique reference frames (SGURFs; more than one when the frame's x axis cannot be
// disambiguated), and per frame a 308-bin histogram whose shape part is binned in that frame's
// octants. Signature: one histogram per frame, frames[i] = cam_from_frame (origin at the
// region's centroid, z along its mean normal). With no smooth region PCL returns a plain VFH:
// one histogram, frame_valid false (that frame's rotation is the identity and its translation
// the cloud's centroid).
// A region whose SGURF is undefined (refinement left a point or two, all at the largest distance
// from their centroid) is left out, as PCL leaves out a region refinement empties; PCL itself
// would abort or return uninitialised memory for it (see ourcvfh.cc). Otherwise the histograms
// and frames are PCL's, bit for bit.
//
// PCL builds the frame's y axis as x cross z, a left-handed frame; we report y = z cross x so
// frames are rotations. Aligning two frames (cam_from_frame_a * frame_b_from_cam) gives the
// same transform either way, since the flip cancels.
struct OurCvfhOptions {
  CvfhOptions clusters;  // read from the same level: "eps_angle", "min_points", ...
  double refine_clusters = 1.0;
  double axis_ratio = 0.8;
  double min_axis_value = 0.925;

  template <class V>
  void VisitFields(V& v) {
    clusters.VisitFields(v);
    v("refine_clusters", refine_clusters,
      "keep region points within refine_clusters x eps_angle of the region's mean normal");
    v("axis_ratio", axis_ratio,
      "x and y are both ambiguous (2 or 4 frames) when their disambiguation scores are closer "
      "than this ratio");
    v("min_axis_value", min_axis_value,
      "with both ambiguous, 4 frames (both signs of both axes) above this score, else 2");
  }
  void Check() const {
    clusters.Check();
    CheckRange("refine_clusters", refine_clusters, 1e-3, 100);
    CheckRange("axis_ratio", axis_ratio, 0, 1);
    CheckRange("min_axis_value", min_axis_value, 0, 1);
  }
};

std::unique_ptr<Descriptor> CreateOurCvfh(const OurCvfhOptions& options = {});

}  // namespace evalrun
