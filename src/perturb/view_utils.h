#pragma once

// Helpers the perturbations share for keeping RenderedView's rectangle contract.

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "render/renderer.h"

namespace evalrun::perturb_internal {

struct PixelRect {
  int x_begin = 0, x_end = 0, y_begin = 0, y_end = 0;
  bool empty() const { return x_begin >= x_end || y_begin >= y_end; }
};

inline PixelRect RectOf(const RenderedView& view) {
  return {view.x_begin, view.x_end, view.y_begin, view.y_end};
}

inline void SetRect(const PixelRect& r, RenderedView* view) {
  if (r.empty()) {
    view->x_begin = view->x_end = view->y_begin = view->y_end = 0;
  } else {
    view->x_begin = r.x_begin;
    view->x_end = r.x_end;
    view->y_begin = r.y_begin;
    view->y_end = r.y_end;
  }
}

// `r` grown by `margin` pixels on every side, clipped to the image.
inline PixelRect Expand(const PixelRect& r, int margin, int width, int height) {
  if (r.empty()) return {};
  return {std::max(0, r.x_begin - margin), std::min(width, r.x_end + margin),
          std::max(0, r.y_begin - margin), std::min(height, r.y_end + margin)};
}

inline PixelRect Union(const PixelRect& a, const PixelRect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x_begin, b.x_begin), std::max(a.x_end, b.x_end),
          std::min(a.y_begin, b.y_begin), std::max(a.y_end, b.y_end)};
}

// The tight rectangle of the pixels inside `search` with depth > 0 or mask > 0.
PixelRect CoveredRect(const RenderedView& view, const PixelRect& search);

// Throws std::logic_error when the buffers do not match the intrinsics or the rectangle is
// outside the image: a perturbation must not read past a malformed view.
void CheckViewShape(const RenderedView& view, const char* who);

// The smallest rectangle holding every non-zero colour value (empty for a black image): colour
// filters that keep black black (blur, JPEG) need not look outside it.
PixelRect NonBlackRect(const RenderedView& view);

// Min and max by value: std::min/max return references, which keeps GCC from turning loops
// over them into branch-free vector code.
inline float MinF(float a, float b) { return a < b ? a : b; }
inline float MaxF(float a, float b) { return a > b ? a : b; }

}  // namespace evalrun::perturb_internal
