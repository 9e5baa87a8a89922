#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `flying_pixels`: at a depth discontinuity a sensor pixel integrates both surfaces and reports
// a depth between them (Sabov & Krüger 2008; the "flying pixels" of time-of-flight and stereo
// cameras). Each pixel with depth that has a 4-neighbour more than `edge_mm` farther (or a
// neighbour with no depth: then "farther" is `trail_m` behind it) becomes, with probability
// `probability`, z + t (z_far - z) with t uniform in [0, 1].
//   depth: changed on those edge pixels only, always between the two surfaces;
//   rgb, mask, rectangle: unchanged.
// Record: "pixels" (flying pixels made), "edge_pixels" (candidates).
struct FlyingPixelsOptions {
  double probability = 0.5;
  double edge_mm = 20;
  double trail_m = 0.3;

  template <class V>
  void VisitFields(V& v) {
    v("probability", probability, "chance that an edge pixel becomes a flying pixel, 0-1");
    v("edge_mm", edge_mm, "smallest depth jump to a neighbour that makes an edge, millimetres");
    v("trail_m", trail_m,
      "how far behind an edge with nothing behind it the mixed depths reach, metres (0: such "
      "edges keep their depth)");
  }
  void Check() const {
    CheckRange("probability", probability, 0, 1);
    CheckRange("edge_mm", edge_mm, 1, 10000);
    CheckRange("trail_m", trail_m, 0, 10);
  }
};

class FlyingPixels : public PerturbationWithOptions<FlyingPixelsOptions> {
 public:
  static constexpr const char* kType = "flying_pixels";
  explicit FlyingPixels(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
