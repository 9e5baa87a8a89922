#pragma once

#include <vector>

#include "perturb/perturbation.h"

namespace evalrun {

// `blur`: Gaussian blur of the colour image (defocus or a little motion of the colour camera),
// sigma_px in pixels, kernel radius ceil(3 sigma), separable, image borders replicated.
// Only the part of the image that is not black (plus the kernel radius) is processed: black
// stays black under a blur, so a clean rendering costs only its object's area.
//   rgb: blurred; depth, mask, rectangle: unchanged (the depth camera is a separate sensor).
struct BlurOptions {
  double sigma_px = 1.0;

  template <class V>
  void VisitFields(V& v) {
    v("sigma_px", sigma_px, "Gaussian sigma, pixels (0 = off)");
  }
  void Check() const { CheckRange("sigma_px", sigma_px, 0, 20); }
};

class Blur : public PerturbationWithOptions<BlurOptions> {
 public:
  static constexpr const char* kType = "blur";
  explicit Blur(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  std::vector<float> kernel_;  // 2 r + 1 weights summing to 1
};

}  // namespace evalrun
