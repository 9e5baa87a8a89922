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
  thread_local std::vector<uint8_t> source;
  source = view->rgb;
  // Inside the margin every sample is in the image: fixed offsets, no clamping.
  int mx = 0, my = 0;
  std::vector<std::ptrdiff_t> offsets(static_cast<size_t>(samples));
  for (size_t s = 0; s < offsets.size(); ++s) {
    mx = std::max(mx, std::abs(dx[s]));
    my = std::max(my, std::abs(dy[s]));
    offsets[s] = 3 * (static_cast<std::ptrdiff_t>(dy[s]) * w + dx[s]);
  }
  const auto blur_pixel = [&](int x, int y) {
    int sum[3] = {0, 0, 0};
    const bool inside = x >= mx && x < w - mx && y >= my && y < h - my;
    const uint8_t* centre = source.data() + 3 * (static_cast<size_t>(y) * w + x);
    for (int s = 0; s < samples; ++s) {
      const uint8_t* p =
          inside
              ? centre + offsets[static_cast<size_t>(s)]
              : source.data() +
                    3 * (static_cast<size_t>(std::clamp(y + dy[static_cast<size_t>(s)], 0, h - 1)) *
                             w +
                         static_cast<size_t>(std::clamp(x + dx[static_cast<size_t>(s)], 0, w - 1)));
      sum[0] += p[0];
      sum[1] += p[1];
      sum[2] += p[2];
    }
    uint8_t* out = view->rgb.data() + 3 * (static_cast<size_t>(y) * w + x);
    for (int c = 0; c < 3; ++c) out[c] = static_cast<uint8_t>((sum[c] + samples / 2) / samples);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) blur_pixel(x, y);
  record->Set("length_px", options_.length_px);
}

}  // namespace evalrun
