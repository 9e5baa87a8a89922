#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `motion_blur`: the colour image smeared along a line, as a camera (or object) moving during
// the exposure blurs it (ImageNet-C's "motion blur"): every pixel becomes the mean of
// `length_px` samples along `angle_deg` (0 = horizontal, counter-clockwise) centred on it,
// nearest-pixel, clamped at the border. Depth is left sharp: the depth sensor's own exposure is
// short and a separate corruption.
//   rgb: blurred over the whole image (the object's colour bleeds into the background);
//   depth, mask, rectangle: unchanged.
// Record: "length_px".
struct MotionBlurOptions {
  double length_px = 9;
  double angle_deg = 0;

  template <class V>
  void VisitFields(V& v) {
    v("length_px", length_px, "length of the blur, pixels (1: none)");
    v("angle_deg", angle_deg, "direction of the motion in the image, degrees");
  }
  void Check() const {
    CheckRange("length_px", length_px, 1, 101);
    CheckRange("angle_deg", angle_deg, -360, 360);
  }
};

class MotionBlur : public PerturbationWithOptions<MotionBlurOptions> {
 public:
  static constexpr const char* kType = "motion_blur";
  explicit MotionBlur(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
