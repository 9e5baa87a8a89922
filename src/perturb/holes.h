#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `holes`: blobs where the sensor reports nothing, as structured-light and time-of-flight
// cameras lose patches on dark, specular or steeply inclined surfaces (Khoshelham & Elberink
// 2012, Sensors 12:1437; RoboDepth's "dropout" family). Discs of radius `radius_px` (each radius
// drawn uniformly in [0.5, 1.5] times it) centred on random pixels that have depth, until
// `fraction` of the object's depth pixels (mask 255, depth > 0) are gone.
//   depth: 0 inside the discs, on and off the object;
//   rgb, mask, rectangle: unchanged (the segmentation is the truth's, as after dropout).
// Record: "fraction" (the share of the object's depth pixels lost), "holes" (discs drawn).
struct HolesOptions {
  double fraction = 0.1;
  double radius_px = 8;

  template <class V>
  void VisitFields(V& v) {
    v("fraction", fraction, "share of the object's depth pixels lost in holes, 0-0.9");
    v("radius_px", radius_px, "mean hole radius, pixels (each drawn in [0.5, 1.5] x it)");
  }
  void Check() const {
    CheckRange("fraction", fraction, 0, 0.9);
    CheckRange("radius_px", radius_px, 1, 200);
  }
};

class Holes : public PerturbationWithOptions<HolesOptions> {
 public:
  static constexpr const char* kType = "holes";
  explicit Holes(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
