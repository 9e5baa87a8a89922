#include "perturb/motion_blur.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <vector>

#include "perturb/view_utils.h"

namespace evalrun {

void MotionBlur::Apply(RenderedView* view, PerturbationRecord* record, Rng&) const {
  perturb_internal::CheckViewShape(*view, kType);
  const int w = view->width(), h = view->height();
  const int samples = std::max(1, static_cast<int>(std::lround(options_.length_px)));
  const double angle = options_.angle_deg * M_PI / 180.0;
  // The samples' offsets, once per view; image rows go down, so "counter-clockwise" is -y.
  std::vector<int> dx(static_cast<size_t>(samples)), dy(static_cast<size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    const double t =
        samples == 1 ? 0.0 : (s - 0.5 * (samples - 1)) * (options_.length_px - 1) / (samples - 1);
    dx[static_cast<size_t>(s)] = static_cast<int>(std::lround(t * std::cos(angle)));
    dy[static_cast<size_t>(s)] = static_cast<int>(std::lround(-t * std::sin(angle)));
  }
  // Black stays black: only pixels within the blur's reach of a non-black one can change.
  const perturb_internal::PixelRect lit = perturb_internal::NonBlackRect(*view);
  record->Set("length_px", options_.length_px);
  if (lit.empty()) return;
  int reach_x = 0, reach_y = 0;
  for (size_t s = 0; s < dx.size(); ++s) {
    reach_x = std::max(reach_x, std::abs(dx[s]));
    reach_y = std::max(reach_y, std::abs(dy[s]));
  }
  const int xa = std::max(0, lit.x_begin - reach_x), xb = std::min(w, lit.x_end + reach_x);
  const int ya = std::max(0, lit.y_begin - reach_y), yb = std::min(h, lit.y_end + reach_y);
  thread_local std::vector<uint8_t> source;
  source = view->rgb;
  // Sums a row at a time, sample by sample: each sample adds one source row shifted by its dx
  // (a contiguous run the compiler vectorises; columns past the border repeat the edge pixel),
  // instead of gathering `samples` pixels per output pixel.
  thread_local std::vector<uint16_t> sum;  // <= 101 x 255
  const size_t row_values = 3 * static_cast<size_t>(w);
  sum.assign(row_values, 0);
  // (sum + n/2) / n exactly: (m + 0.5) / n is at least 0.5 / n from an integer, far more than
  // the float product's error (< 2e-3 for m < 2^15).
  const float inverse = 1.0f / static_cast<float>(samples);
  const uint16_t half = static_cast<uint16_t>(samples / 2);
  for (int y = ya; y < yb; ++y) {
    std::fill(sum.begin() + 3 * xa, sum.begin() + 3 * xb, uint16_t{0});
    for (int s = 0; s < samples; ++s) {
      const int shift = dx[static_cast<size_t>(s)];
      const uint8_t* row =
          source.data() +
          row_values * static_cast<size_t>(std::clamp(y + dy[static_cast<size_t>(s)], 0, h - 1));
      // Output columns [x0, x1) read source column x + shift inside the image; the others the
      // edge column.
      const int x0 = std::clamp(-shift, xa, xb), x1 = std::clamp(w - shift, x0, xb);
      for (int x = xa; x < x0; ++x)
        for (int c = 0; c < 3; ++c) sum[3 * static_cast<size_t>(x) + c] += row[c];
      if (x1 > x0) {
        // __restrict: uint8_t may alias anything, and without it the adds are not vectorised.
        const uint8_t* __restrict from = row + 3 * static_cast<size_t>(x0 + shift);
        uint16_t* __restrict to = sum.data() + 3 * static_cast<size_t>(x0);
        for (size_t i = 0; i < 3 * static_cast<size_t>(x1 - x0); ++i)
          to[i] = static_cast<uint16_t>(to[i] + from[i]);
      }
      const uint8_t* last = row + 3 * static_cast<size_t>(w - 1);
      for (int x = x1; x < xb; ++x)
        for (int c = 0; c < 3; ++c) sum[3 * static_cast<size_t>(x) + c] += last[c];
    }
    uint8_t* __restrict out = view->rgb.data() + row_values * static_cast<size_t>(y);
    const uint16_t* __restrict total = sum.data();
    for (size_t i = 3 * static_cast<size_t>(xa); i < 3 * static_cast<size_t>(xb); ++i) {
      const int32_t m = total[i] + half;
      out[i] = static_cast<uint8_t>(static_cast<int32_t>((static_cast<float>(m) + 0.5f) * inverse));
    }
  }
}

}  // namespace evalrun
