#include "perturb/colour_adjust.h"

#include <algorithm>
#include <cmath>

#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::MaxF;
using perturb_internal::MinF;

namespace {

void ApplyLut(const std::array<uint8_t, 256>& lut, RenderedView* view) {
  for (uint8_t& v : view->rgb) v = lut[v];
}

}  // namespace

Gain::Gain(const Options& options) : PerturbationWithOptions(options) {
  for (int v = 0; v < 256; ++v)
    lut_[v] = static_cast<uint8_t>(std::lround(std::min(255.0, options_.factor * v)));
  saturating_ = 256;
  for (int v = 255; v >= 1 && options_.factor * v >= 255.0; --v) saturating_ = v;
}

void Gain::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  size_t saturated = 0;
  for (uint8_t v : view->rgb) saturated += v >= saturating_;
  ApplyLut(lut_, view);
  record->Set("saturated_fraction",
              view->rgb.empty() ? 0.0 : static_cast<double>(saturated) / view->rgb.size());
}

Gamma::Gamma(const Options& options) : PerturbationWithOptions(options) {
  for (int v = 0; v < 256; ++v)
    lut_[v] = static_cast<uint8_t>(std::lround(255.0 * std::pow(v / 255.0, options_.gamma)));
}

void Gamma::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  ApplyLut(lut_, view);
}

HueShift::HueShift(const Options& options) : PerturbationWithOptions(options) {
  double sectors = std::fmod(options_.degrees / 60.0, 6.0);
  if (sectors < 0) sectors += 6.0;
  shift_sectors_ = static_cast<float>(sectors);
}

void HueShift::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  // Branch-free and in blocks of float arrays, so the compiler vectorises it: on a noisy image
  // the per-pixel branches of the textbook conversion are mispredicted most of the time.
  constexpr size_t kBlock = 256;
  float r[kBlock], g[kBlock], b[kBlock];
  const float shift = shift_sectors_;
  uint8_t* rgb = view->rgb.data();
  const size_t pixels = view->rgb.size() / 3;
  for (size_t begin = 0; begin < pixels; begin += kBlock) {
    const size_t n = std::min(kBlock, pixels - begin);
    uint8_t* p = rgb + 3 * begin;
    // Greys keep their value; a clean rendering is mostly black background.
    bool any_colour = false;
    for (size_t i = 0; i < n; ++i)
      any_colour |= (p[3 * i] != p[3 * i + 1]) | (p[3 * i] != p[3 * i + 2]);
    if (!any_colour) continue;
    for (size_t i = 0; i < n; ++i) {
      r[i] = p[3 * i];
      g[i] = p[3 * i + 1];
      b[i] = p[3 * i + 2];
    }
    for (size_t i = 0; i < n; ++i) {
      const float hi = MaxF(r[i], MaxF(g[i], b[i]));
      const float lo = MinF(r[i], MinF(g[i], b[i]));
      const float c = hi - lo;
      const float inv = 1.0f / MaxF(c, 1.0f);
      // HSV hue in sectors [0, 6): 0 red, 2 green, 4 blue.
      float h_r = (g[i] - b[i]) * inv;
      h_r += h_r < 0 ? 6.0f : 0.0f;
      const float h_g = (b[i] - r[i]) * inv + 2, h_b = (r[i] - g[i]) * inv + 4;
      float h = hi == r[i] ? h_r : (hi == g[i] ? h_g : h_b);
      h += shift;
      h -= h >= 6 ? 6.0f : 0.0f;
      // HSV to RGB as channel = V - C * clamp(min(k, 4 - k), 0, 1), k = (n + H) mod 6 with
      // n = 5, 3, 1 for red, green, blue (Smith 1978, in its branch-free form).
      const auto channel = [&](float offset) {
        float k = offset + h;
        k -= k >= 6 ? 6.0f : 0.0f;
        const float ramp = MinF(MaxF(MinF(k, 4 - k), 0.0f), 1.0f);
        return hi - c * ramp + 0.5f;
      };
      // Greys (c = 0) come out as hi, unchanged.
      r[i] = channel(5);
      g[i] = channel(3);
      b[i] = channel(1);
    }
    for (size_t i = 0; i < n; ++i) {
      p[3 * i] = static_cast<uint8_t>(r[i]);
      p[3 * i + 1] = static_cast<uint8_t>(g[i]);
      p[3 * i + 2] = static_cast<uint8_t>(b[i]);
    }
  }
}

}  // namespace evalrun
