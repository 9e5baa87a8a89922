#pragma once

// Plain display-space colour changes of the whole image (background included), for quick
// studies: deterministic, by look-up table. Depth, mask and rectangle are unchanged.

#include <array>
#include <cstdint>

#include "perturb/perturbation.h"

namespace evalrun {

// `gain`: v' = clip(round(factor * v)): a brighter or darker exposure without a sensor model
// (see `illumination` for one). Record: "saturated_fraction".
struct GainOptions {
  double factor = 1.0;

  template <class V>
  void VisitFields(V& v) {
    v("factor", factor, "multiplies every 8-bit value, clipped at 255");
  }
  void Check() const { CheckRange("factor", factor, 0, 100); }
};

class Gain : public PerturbationWithOptions<GainOptions> {
 public:
  static constexpr const char* kType = "gain";
  explicit Gain(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  std::array<uint8_t, 256> lut_;
  int saturating_;  // the smallest input value that reaches 255 (256: none)
};

// `gamma`: v' = round(255 (v / 255)^gamma): gamma > 1 darkens mid-tones, < 1 brightens them;
// black and white stay.
struct GammaOptions {
  double gamma = 1.0;

  template <class V>
  void VisitFields(V& v) {
    v("gamma", gamma, "exponent on the normalised 8-bit values");
  }
  void Check() const { CheckRange("gamma", gamma, 0.05, 20); }
};

class Gamma : public PerturbationWithOptions<GammaOptions> {
 public:
  static constexpr const char* kType = "gamma";
  explicit Gamma(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  std::array<uint8_t, 256> lut_;
};

// `hue_shift`: adds `degrees` to every pixel's HSV hue (Smith, "Color gamut transform pairs",
// SIGGRAPH 1978), keeping its HSV saturation and value, so greys stay and red becomes green at
// +120. Exact up to the 8-bit rounding.
struct HueShiftOptions {
  double degrees = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("degrees", degrees, "hue rotation, degrees (red towards green for positive values)");
  }
  void Check() const { CheckRange("degrees", degrees, -360, 360); }
};

class HueShift : public PerturbationWithOptions<HueShiftOptions> {
 public:
  static constexpr const char* kType = "hue_shift";
  explicit HueShift(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  float shift_sectors_;  // the shift in hue sectors of 60 degrees, in [0, 6)
};

}  // namespace evalrun
