#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `outliers`: spurious depth returns, in front of and behind the object (multipath, sunlight,
// a neighbour's projector; ModelNet-C's "add global" for a depth image). `fraction` times the
// object's depth pixels, drawn uniformly in the view's rectangle grown by `margin_px`, get the
// median object depth plus a uniform offset in [-range_m, +range_m] (kept at >= 0.1 m).
//   depth: set on those pixels, whatever they held (on the object, or empty);
//   mask, rgb: unchanged (a pixel off the object can now have depth with mask 0);
//   rectangle: grown to hold the new pixels.
// Record: "pixels" (outliers written), "fraction" (of the object's depth pixels).
struct OutliersOptions {
  double fraction = 0.02;
  double range_m = 0.2;
  int margin_px = 20;

  template <class V>
  void VisitFields(V& v) {
    v("fraction", fraction, "outlier pixels as a share of the object's depth pixels, 0-1");
    v("range_m", range_m, "largest distance of an outlier in front of or behind the object, m");
    v("margin_px", margin_px, "how far around the object's rectangle outliers land, pixels");
  }
  void Check() const {
    CheckRange("fraction", fraction, 0, 1);
    CheckRange("range_m", range_m, 0, 10);
    CheckRange("margin_px", margin_px, 0, 1000);
  }
};

class Outliers : public PerturbationWithOptions<OutliersOptions> {
 public:
  static constexpr const char* kType = "outliers";
  explicit Outliers(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
