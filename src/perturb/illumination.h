#pragma once

#include "perturb/fast_random.h"
#include "perturb/perturbation.h"

namespace evalrun {

// `illumination`: the scene lit at `lux` instead of the lighting the view was rendered with,
// seen by a camera whose exposure and gain stay fixed at what is right for reference_lux.
// VCSH (Wang et al. 2014, Fig. 11) measured its descriptor from 10 to 700 lux with the models
// captured at about 230 lux; "most common indoor and outdoor light" is 150 to 400 lux.
// The rendered image is taken as the exposure at reference_lux, a white facing surface just
// reaching full well. Per channel value:
//   linear = sRGB^-1(v / 255)                    (IEC 61966-2-1 transfer curve)
//   mean electrons  mu = linear * full_well * lux / reference_lux
//   electrons = round(mu + N(0, mu + read_noise^2)), clipped to [0, full_well]
//               (shot noise: Poisson, here its Gaussian approximation; read noise: Gaussian)
//   v' = 255 * sRGB(electrons / full_well), rounded to 8 bits.
// So 10 lux is dark and noisy, and 700 lux saturates everything above a third of white.
// The output distribution of each input value follows from these steps exactly; it is computed
// once and sampled by inverse CDF (perturb_internal::ByteSampler), about 1 ns a value.
// Defaults: 6000 e- full well and 4 e- read noise, typical of the small-pixel CMOS sensors of
// RGB-D cameras. The whole image is affected, background included (black stays ~0 plus read
// noise). Independent per pixel and channel.
//   rgb: as above; depth, mask, rectangle: unchanged.
// Record: "saturated_fraction" (channel values that came out at 255).
struct IlluminationOptions {
  double lux = 230.0;
  double reference_lux = 230.0;
  double full_well_electrons = 6000.0;
  double read_noise_electrons = 4.0;

  template <class V>
  void VisitFields(V& v) {
    v("lux", lux, "scene illuminance, lux");
    v("reference_lux", reference_lux, "illuminance the camera exposure is set for (VCSH: 230)");
    v("full_well_electrons", full_well_electrons, "sensor full-well capacity, electrons");
    v("read_noise_electrons", read_noise_electrons, "read noise sigma, electrons");
  }
  void Check() const {
    CheckRange("lux", lux, 0, 1e6);
    CheckRange("reference_lux", reference_lux, 1e-3, 1e6);
    CheckRange("full_well_electrons", full_well_electrons, 100, 200000);
    CheckRange("read_noise_electrons", read_noise_electrons, 0, 1000);
  }
};

class Illumination : public PerturbationWithOptions<IlluminationOptions> {
 public:
  static constexpr const char* kType = "illumination";
  explicit Illumination(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  perturb_internal::ByteSampler sampler_;
};

// The sRGB transfer curve (IEC 61966-2-1), both ways, on [0, 1].
double SrgbToLinear(double v);
double LinearToSrgb(double linear);

}  // namespace evalrun
