#include "perturb/rgb_noise.h"

#include <algorithm>
#include <cmath>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;

RgbNoise::RgbNoise(const Options& options) : PerturbationWithOptions(options) {
  if (options_.sigma > 0) {
    const double sigma = options_.sigma;
    // P(clip(v + round(sigma z)) <= o): clipping at 0 folds the lower tail into o = 0.
    gaussian_ = std::make_unique<const perturb_internal::ByteSampler>([sigma](int v, int o) {
      return o >= 255 ? 1.0 : perturb_internal::NormalCdf((o - v + 0.5) / sigma);
    });
  }
}

void RgbNoise::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  uint8_t* rgb = view->rgb.data();
  const size_t size = view->rgb.size();
  if (gaussian_ != nullptr) gaussian_->Apply(fast, rgb, size);
  size_t replaced = 0;
  const size_t pixels = size / 3;
  if (options_.salt_pepper_fraction > 0) {
    // A 16-bit uniform decides per pixel (four pixels per draw; the fraction is resolved to
    // 1/65536), and only a replaced pixel draws its colour.
    const uint32_t below =
        static_cast<uint32_t>(std::lround(options_.salt_pepper_fraction * 65536.0));
    const bool random_colour = options_.salt_pepper_colors == Options::SaltPepperColors::kRandom;
    uint64_t bits = 0;
    for (size_t p = 0; p < pixels; ++p, bits >>= 16) {
      if (p % 4 == 0) bits = fast.Next();
      if ((bits & 0xffff) >= below) continue;
      ++replaced;
      const uint64_t r = fast.Next();
      uint8_t* px = rgb + 3 * p;
      if (random_colour) {
        px[0] = static_cast<uint8_t>(r);
        px[1] = static_cast<uint8_t>(r >> 8);
        px[2] = static_cast<uint8_t>(r >> 16);
      } else {
        px[0] = px[1] = px[2] = (r >> 63) ? 255 : 0;
      }
    }
  }
  record->Set("salt_pepper_fraction", pixels > 0 ? static_cast<double>(replaced) / pixels : 0.0);
}

}  // namespace evalrun
