#pragma once

#include <memory>

#include "perturb/fast_random.h"
#include "perturb/perturbation.h"

namespace evalrun {

// `rgb_noise`: colour-camera noise on the whole image, background included.
//   sigma: zero-mean Gaussian noise on every channel value, in 8-bit levels, independent per
//          pixel and channel, rounded and clipped to 0..255 (sampled from that exact output
//          distribution by inverse CDF, perturb_internal::ByteSampler);
//   salt_pepper_fraction: that fraction of pixels (chosen independently) replaced by black or
//          white (salt_pepper_colors "black_white") or by a uniformly random colour ("random"),
//          the per-pixel noise level of CCH (Ekvall et al. 2003, Fig. 8: 25 % noise leaves 56 %
//          of the pixel pairs intact).
//   rgb: as above; depth, mask, rectangle: unchanged.
// Record: "salt_pepper_fraction" (the achieved fraction of replaced pixels).
struct RgbNoiseOptions {
  enum class SaltPepperColors { kBlackWhite, kRandom };
  double sigma = 0.0;
  double salt_pepper_fraction = 0.0;
  SaltPepperColors salt_pepper_colors = SaltPepperColors::kBlackWhite;

  template <class V>
  void VisitFields(V& v) {
    v("sigma", sigma, "Gaussian noise sigma, 8-bit levels");
    v("salt_pepper_fraction", salt_pepper_fraction, "fraction of pixels replaced");
    v("salt_pepper_colors", salt_pepper_colors, "what replaced pixels become",
      {{"black_white", SaltPepperColors::kBlackWhite}, {"random", SaltPepperColors::kRandom}});
  }
  void Check() const {
    CheckRange("sigma", sigma, 0, 255);
    CheckRange("salt_pepper_fraction", salt_pepper_fraction, 0, 1);
  }
};

class RgbNoise : public PerturbationWithOptions<RgbNoiseOptions> {
 public:
  static constexpr const char* kType = "rgb_noise";
  explicit RgbNoise(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  std::unique_ptr<const perturb_internal::ByteSampler> gaussian_;  // null when sigma is 0
};

}  // namespace evalrun
