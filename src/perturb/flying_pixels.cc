#include "perturb/flying_pixels.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;

void FlyingPixels::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  const int w = view->width(), h = view->height();
  const float edge = static_cast<float>(options_.edge_mm * 1e-3);
  const float trail = static_cast<float>(options_.trail_m);
  // Decided on the clean depths, so a pixel made to fly does not make its neighbour an edge. A
  // copy of the whole image (one memcpy) beats copying the rectangle and bounds-checking each
  // neighbour: 0.24 against 0.38 ms on a 64k-pixel object (perturb_bench).
  thread_local std::vector<float> clean;
  clean = view->depth;
  size_t edges = 0, flying = 0;
  for (int y = view->y_begin; y < view->y_end; ++y)
    for (int x = view->x_begin; x < view->x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const float z = clean[i];
      if (!(z > 0.0f)) continue;
      float far = 0.0f;  // the farthest surface across an edge
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const float n = clean[static_cast<size_t>(ny) * w + nx];
        const float behind = n > 0.0f ? n : (trail > 0.0f ? z + trail : 0.0f);
        if (behind - z > edge) far = std::max(far, behind);
      }
      if (far == 0.0f) continue;
      ++edges;
      if (fast.Uniform() >= options_.probability) continue;
      view->depth[i] = z + static_cast<float>(fast.Uniform()) * (far - z);
      ++flying;
    }
  record->Set("pixels", static_cast<double>(flying));
  record->Set("edge_pixels", static_cast<double>(edges));
}

}  // namespace evalrun
