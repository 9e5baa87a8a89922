#include "perturb/view_utils.h"

#include <string>

#include "util/error.h"

namespace evalrun::perturb_internal {

PixelRect CoveredRect(const RenderedView& view, const PixelRect& search) {
  const int w = view.width();
  PixelRect r{search.x_end, search.x_begin, search.y_end, search.y_begin};
  for (int y = search.y_begin; y < search.y_end; ++y) {
    const float* depth = view.depth.data() + static_cast<size_t>(y) * w;
    const uint8_t* mask = view.mask.data() + static_cast<size_t>(y) * w;
    int first = search.x_end, last = search.x_begin - 1;
    for (int x = search.x_begin; x < search.x_end; ++x) {
      if (depth[x] > 0.0f || mask[x] != 0) {
        first = std::min(first, x);
        last = x;
      }
    }
    if (last >= first) {
      r.x_begin = std::min(r.x_begin, first);
      r.x_end = std::max(r.x_end, last + 1);
      r.y_begin = std::min(r.y_begin, y);
      r.y_end = y + 1;
    }
  }
  return r.empty() ? PixelRect{} : r;
}

void CheckViewShape(const RenderedView& view, const char* who) {
  const size_t pixels = static_cast<size_t>(view.width()) * view.height();
  EVALRUN_CHECK(view.width() > 0 && view.height() > 0 && view.rgb.size() == 3 * pixels &&
                    view.depth.size() == pixels && view.mask.size() == pixels,
                std::string(who) + ": view buffers do not match its intrinsics");
  EVALRUN_CHECK(0 <= view.x_begin && view.x_begin <= view.x_end && view.x_end <= view.width() &&
                    0 <= view.y_begin && view.y_begin <= view.y_end && view.y_end <= view.height(),
                std::string(who) + ": view rectangle outside the image");
}

PixelRect NonBlackRect(const RenderedView& view) {
  const int w = view.width(), h = view.height();
  PixelRect rect{w, 0, h, 0};
  const size_t row_values = 3 * static_cast<size_t>(w);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = view.rgb.data() + row_values * static_cast<size_t>(y);
    uint8_t any = 0;
    for (size_t i = 0; i < row_values; ++i) any |= row[i];  // vectorised; then find the ends
    if (any == 0) continue;
    size_t first = 0, last = row_values - 1;
    while (row[first] == 0) ++first;
    while (row[last] == 0) --last;
    rect.x_begin = std::min(rect.x_begin, static_cast<int>(first / 3));
    rect.x_end = std::max(rect.x_end, static_cast<int>(last / 3) + 1);
    rect.y_begin = std::min(rect.y_begin, y);
    rect.y_end = y + 1;
  }
  return rect.empty() ? PixelRect{} : rect;
}

}  // namespace evalrun::perturb_internal
