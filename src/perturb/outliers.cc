#include "perturb/outliers.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;

void Outliers::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  const int w = view->width(), h = view->height();
  thread_local std::vector<float> depths;
  depths.clear();
  for (int y = view->y_begin; y < view->y_end; ++y)
    for (int x = view->x_begin; x < view->x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (view->mask[i] > 0 && view->depth[i] > 0.0f) depths.push_back(view->depth[i]);
    }
  size_t written = 0;
  const size_t count = static_cast<size_t>(std::lround(options_.fraction * depths.size()));
  const perturb_internal::PixelRect area =
      perturb_internal::Expand(perturb_internal::RectOf(*view), options_.margin_px, w, h);
  if (count > 0 && !area.empty()) {
    std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2),
                     depths.end());
    const double median = depths[depths.size() / 2];
    const auto aw = static_cast<uint32_t>(area.x_end - area.x_begin);
    const auto ah = static_cast<uint32_t>(area.y_end - area.y_begin);
    for (; written < count; ++written) {
      const int x = area.x_begin + static_cast<int>(fast.Below(aw));
      const int y = area.y_begin + static_cast<int>(fast.Below(ah));
      const double offset = options_.range_m * (2 * fast.Uniform() - 1);
      view->depth[static_cast<size_t>(y) * w + x] =
          static_cast<float>(std::max(0.1, median + offset));
    }
    perturb_internal::SetRect(perturb_internal::CoveredRect(*view, area), view);
  }
  record->Set("pixels", static_cast<double>(written));
  record->Set("fraction", depths.empty()
                              ? 0.0
                              : static_cast<double>(written) / static_cast<double>(depths.size()));
}

}  // namespace evalrun
