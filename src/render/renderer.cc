#include "render/renderer.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "config/check.h"

namespace evalrun {

void RenderOptions::Check() const {
  // OptionError with the keys of VisitFields, so the config reader can name the full path.
  // Written as !(a > b) so NaN is rejected too.
  if (!(near_plane > 0) || !std::isfinite(near_plane)) {
    throw OptionError("near", fmt::format("expected a positive number, found {}", near_plane));
  }
  if (!(far_plane > near_plane) || !std::isfinite(far_plane)) {
    throw OptionError("far", fmt::format("expected a finite number greater than near ({}), "
                                         "found {}",
                                         near_plane, far_plane));
  }
}

size_t RenderedView::CountMaskPixels() const {
  // The whole buffer, not just the covered rectangle: views built or edited by hand (tests,
  // perturbations) need not keep the rectangle tight, and 300 kB count in microseconds.
  return static_cast<size_t>(
      std::count_if(mask.begin(), mask.end(), [](uint8_t m) { return m != 0; }));
}

}  // namespace evalrun
