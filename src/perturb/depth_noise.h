#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `depth_noise`: zero-mean Gaussian noise of standard deviation sigma_mm on the depth of every
// pixel with depth > 0, independently per pixel. Source: VOSCH (Kanezaki et al. 2011, sec.
// VI-B) tested with sigma in {0.5, 1.0, ..., 5.0} mm, "set to correspond to the actual noise
// levels of a Kinect sensor". VOSCH perturbed all three point coordinates; a depth image can
// only carry noise along z, which moves each back-projected point along its viewing ray (the
// dominant, axial component of a depth camera's noise).
//   depth: z + N(0, sigma^2), kept above 1 mm (a sensor reports no negative depth);
//   rgb, mask, rectangle: unchanged.
// Record: "sigma_mm" (the realised standard deviation), "pixels" (how many were perturbed).
struct DepthNoiseOptions {
  double sigma_mm = 1.0;

  template <class V>
  void VisitFields(V& v) {
    v("sigma_mm", sigma_mm, "standard deviation of the depth noise, millimetres");
  }
  void Check() const { CheckRange("sigma_mm", sigma_mm, 0, 100); }
};

class DepthNoise : public PerturbationWithOptions<DepthNoiseOptions> {
 public:
  static constexpr const char* kType = "depth_noise";
  explicit DepthNoise(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
