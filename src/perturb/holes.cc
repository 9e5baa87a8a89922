#include "perturb/holes.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;

void Holes::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  const int w = view->width(), h = view->height();
  // The object's depth pixels: the fraction is of these; the centres are drawn among them so
  // every hole bites the object (a hole in empty space changes nothing).
  thread_local std::vector<uint32_t> object;
  object.clear();
  for (int y = view->y_begin; y < view->y_end; ++y)
    for (int x = view->x_begin; x < view->x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (view->mask[i] > 0 && view->depth[i] > 0.0f) object.push_back(static_cast<uint32_t>(i));
    }
  const size_t target = static_cast<size_t>(std::lround(options_.fraction * object.size()));
  size_t lost = 0, holes = 0;
  // Bounded: each disc removes at least its centre, and a centre that already has no depth is
  // a wasted draw; 64 tries per wanted pixel end it on pathological views.
  for (size_t tries = 0; lost < target && tries < 64 * target + 64; ++tries) {
    const uint32_t centre = object[fast.Below(static_cast<uint32_t>(object.size()))];
    if (!(view->depth[centre] > 0.0f)) continue;
    const double radius = options_.radius_px * (0.5 + fast.Uniform());
    const int r = static_cast<int>(std::ceil(radius));
    const int cx = static_cast<int>(centre % static_cast<uint32_t>(w));
    const int cy = static_cast<int>(centre / static_cast<uint32_t>(w));
    for (int y = std::max(0, cy - r); y <= std::min(h - 1, cy + r); ++y)
      for (int x = std::max(0, cx - r); x <= std::min(w - 1, cx + r); ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > radius * radius) continue;
        const size_t i = static_cast<size_t>(y) * w + x;
        if (!(view->depth[i] > 0.0f)) continue;
        lost += view->mask[i] > 0;
        view->depth[i] = 0.0f;
      }
    ++holes;
  }
  record->Set("fraction", object.empty() ? 0.0 : static_cast<double>(lost) / object.size());
  record->Set("holes", static_cast<double>(holes));
}

}  // namespace evalrun
