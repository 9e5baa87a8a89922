#include "perturb/illumination.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

double SrgbToLinear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double LinearToSrgb(double linear) {
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
}

namespace {

// P(out <= o | in = v) for the sensor model in the header.
perturb_internal::ByteSampler MakeSampler(const IlluminationOptions& options) {
  const int full_well = std::max(1, static_cast<int>(std::lround(options.full_well_electrons)));
  const double exposure = options.lux / options.reference_lux;
  const double read_var = options.read_noise_electrons * options.read_noise_electrons;
  // The largest electron count whose 8-bit output is <= o (the output grows with the count).
  std::vector<int> last_count(256, -1);
  for (int e = 0; e <= full_well; ++e) {
    const double out =
        255.0 * std::clamp(LinearToSrgb(static_cast<double>(e) / full_well), 0.0, 1.0);
    last_count[static_cast<int>(std::lround(out))] = e;
  }
  for (int o = 1; o < 256; ++o) last_count[o] = std::max(last_count[o], last_count[o - 1]);
  std::vector<double> mean(256), sigma(256);
  for (int v = 0; v < 256; ++v) {
    mean[v] = SrgbToLinear(v / 255.0) * full_well * exposure;
    sigma[v] = std::sqrt(mean[v] + read_var);
  }
  return perturb_internal::ByteSampler([&](int v, int o) {
    const int e = last_count[o];
    if (e < 0) return 0.0;
    if (e >= full_well) return 1.0;
    // Counts below zero are clipped to 0, so they are <= every e >= 0.
    if (!(sigma[v] > 0)) return std::lround(mean[v]) <= e ? 1.0 : 0.0;
    return perturb_internal::NormalCdf((e + 0.5 - mean[v]) / sigma[v]);
  });
}

}  // namespace

Illumination::Illumination(const Options& options)
    : PerturbationWithOptions(options), sampler_(MakeSampler(options_)) {}

void Illumination::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  perturb_internal::FastRng fast = perturb_internal::FastRng::From(rng);
  sampler_.Apply(fast, view->rgb.data(), view->rgb.size());
  size_t saturated = 0;
  for (uint8_t v : view->rgb) saturated += v == 255;
  record->Set("saturated_fraction",
              view->rgb.empty() ? 0.0 : static_cast<double>(saturated) / view->rgb.size());
}

}  // namespace evalrun
