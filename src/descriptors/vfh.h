#pragma once

#include <memory>

#include "descriptors/descriptor.h"

namespace evalrun {

// Viewpoint Feature Histogram (Rusu et al., IROS 2010) through PCL's VFHEstimation, 308 bins:
// the angles f1..f3 between the centroid's mean normal and every point's normal (45 bins
// each), the centroid distance f4 (45 bins) and the angle of each normal to the viewing
// direction (128 bins). Depends on the viewpoint by design, so it is invariant to moving the
// points and the viewpoint together, not the points alone. Needs normals.
struct VfhOptions {
  bool normalize_bins = true;
  bool normalize_distance = true;
  bool size_component = false;

  template <class V>
  void VisitFields(V& v) {
    v("normalize_bins", normalize_bins,
      "scale each part to sum 100, so views with different point counts compare (PCL's "
      "recognition framework: true)");
    v("normalize_distance", normalize_distance,
      "bin f4 relative to the farthest point, not in cm (framework: true; only matters with "
      "size_component)");
    v("size_component", size_component,
      "fill the 45 f4 distance bins (PCL's default and the framework leave them 0)");
  }
  void Check() const {}
};

std::unique_ptr<Descriptor> CreateVfh(const VfhOptions& options = {});

}  // namespace evalrun
