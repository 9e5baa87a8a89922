#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `distance`: moves the camera along the line through the model origin (the point a view-sphere
// camera looks at, geometry/view_sampling.h), so the object keeps its place in the image and
// changes its size: the translation of cam_from_model is scaled to length distance_m when that
// is set (> 0), else by `scale`. CCH (Ekvall et al. 2003) tested scale changes 0.5..2.0. Acts
// before rendering. Record: "distance_m" (the distance rendered at).
struct DistanceOptions {
  double scale = 1.0;
  double distance_m = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("scale", scale, "factor on the camera's distance to the model origin");
    v("distance_m", distance_m, "absolute distance to the model origin, metres (0 = use scale)");
  }
  void Check() const {
    CheckRange("scale", scale, 1e-3, 1e3);
    CheckRange("distance_m", distance_m, 0, 1e4);
  }
};

class Distance : public PerturbationWithOptions<DistanceOptions> {
 public:
  static constexpr const char* kType = "distance";
  explicit Distance(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  bool ChangesRenderSetup() const override { return true; }
  void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
