#include "perturb/resolution.h"

#include <algorithm>

#include "perturb/view_utils.h"
#include "util/error.h"

namespace evalrun {

void Resolution::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  const int k = options_.factor;
  const int w = view->width(), h = view->height();
  const int nw = w / k, nh = h / k;
  EVALRUN_CHECK(nw > 0 && nh > 0, "resolution: the factor is larger than the image");
  record->Set("width", nw);
  record->Set("height", nh);
  if (k == 1) return;
  const bool use_min = options_.depth_mode == Options::DepthMode::kMin;
  const int area = k * k, centre = k / 2;
  uint8_t* rgb = view->rgb.data();
  float* depth = view->depth.data();
  uint8_t* mask = view->mask.data();
  // In place: output pixel (x', y') lands at index y' nw + x', never past the first input pixel
  // of its block (k y' w + k x'), and every later block reads only higher indices.
  for (int oy = 0; oy < nh; ++oy) {
    for (int ox = 0; ox < nw; ++ox) {
      const size_t first = static_cast<size_t>(k) * oy * w + static_cast<size_t>(k) * ox;
      int sum[3] = {0, 0, 0};
      for (int by = 0; by < k; ++by) {
        const uint8_t* p = rgb + 3 * (first + static_cast<size_t>(by) * w);
        for (int i = 0; i < 3 * k; i += 3) {
          sum[0] += p[i];
          sum[1] += p[i + 1];
          sum[2] += p[i + 2];
        }
      }
      size_t source = first + static_cast<size_t>(centre) * w + centre;
      if (use_min) {
        float best = 0.0f;
        for (int by = 0; by < k; ++by) {
          for (int bx = 0; bx < k; ++bx) {
            const size_t i = first + static_cast<size_t>(by) * w + bx;
            if (depth[i] > 0.0f && (best == 0.0f || depth[i] < best)) {
              best = depth[i];
              source = i;
            }
          }
        }
      }
      const float d = depth[source];
      const uint8_t m = mask[source];
      const size_t out = static_cast<size_t>(oy) * nw + ox;
      for (int c = 0; c < 3; ++c)
        rgb[3 * out + c] = static_cast<uint8_t>((sum[c] + area / 2) / area);
      depth[out] = d;
      mask[out] = m;
    }
  }
  const size_t pixels = static_cast<size_t>(nw) * nh;
  view->rgb.resize(3 * pixels);
  view->depth.resize(pixels);
  view->mask.resize(pixels);
  const perturb_internal::PixelRect old = perturb_internal::RectOf(*view);
  Intrinsics& in = view->intrinsics;
  in.width = nw;
  in.height = nh;
  in.fx /= k;
  in.fy /= k;
  in.cx = (in.cx + 0.5) / k - 0.5;
  in.cy = (in.cy + 0.5) / k - 0.5;
  const perturb_internal::PixelRect mapped{
      std::min(nw, old.x_begin / k), std::min(nw, (old.x_end + k - 1) / k),
      std::min(nh, old.y_begin / k), std::min(nh, (old.y_end + k - 1) / k)};
  perturb_internal::SetRect(perturb_internal::CoveredRect(*view, mapped), view);
}

}  // namespace evalrun
