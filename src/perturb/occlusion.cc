#include "perturb/occlusion.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;
using perturb_internal::PixelRect;

namespace {

// A float's bits as an unsigned integer with the same order, so (coordinate, scan index) pairs
// pack into one 64-bit key and ties break by scan order.
uint32_t OrderedBits(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
}

struct Scratch {
  std::vector<uint32_t> pixels;  // scan indices of the object's visible pixels
  std::vector<uint64_t> keys;
  std::vector<float> distances;
};

}  // namespace

void Occlusion::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  // Always the same draws in the same order, whatever the options use.
  const uint32_t side_draw = fast.Below(4);
  const double tilt_draw = fast.Uniform();
  const double box_draw = fast.Uniform();

  const int width = view->width(), height = view->height();
  const int side = options_.side == Options::Side::kRandom ? static_cast<int>(side_draw)
                                                           : static_cast<int>(options_.side) - 1;
  const auto finish = [&](double fraction, double depth, size_t drawn) {
    record->Set("fraction", fraction);
    record->Set("side", side);
    record->Set("depth_m", depth);
    record->Set("pixels", static_cast<double>(drawn));
  };

  thread_local Scratch scratch;
  std::vector<uint32_t>& pixels = scratch.pixels;
  pixels.clear();
  PixelRect object{width, 0, height, 0};
  float min_depth = std::numeric_limits<float>::infinity();
  for (int y = view->y_begin; y < view->y_end; ++y) {
    const size_t row = static_cast<size_t>(y) * width;
    for (int x = view->x_begin; x < view->x_end; ++x) {
      if (view->mask[row + x] == 0) continue;
      pixels.push_back(static_cast<uint32_t>(row + x));
      object.x_begin = std::min(object.x_begin, x);
      object.x_end = std::max(object.x_end, x + 1);
      object.y_begin = std::min(object.y_begin, y);
      object.y_end = y + 1;
      const float d = view->depth[row + x];
      if (d > 0.0f) min_depth = std::min(min_depth, d);
    }
  }
  const size_t n = pixels.size();
  const size_t k = std::min(n, static_cast<size_t>(std::llround(options_.fraction * n)));
  if (k == 0) {
    finish(0.0, 0.0, 0);
    return;
  }
  if (!std::isfinite(min_depth)) {
    // No depth on the object (e.g. all dropped out): in front of whatever else has depth.
    for (int y = view->y_begin; y < view->y_end; ++y)
      for (int x = view->x_begin; x < view->x_end; ++x) {
        const float d = view->depth[static_cast<size_t>(y) * width + x];
        if (d > 0.0f) min_depth = std::min(min_depth, d);
      }
  }
  // A sensor with nothing in range at all still sees the occluder's colour; it gets no depth.
  const float occluder_depth =
      std::isfinite(min_depth)
          ? std::max(min_depth - static_cast<float>(options_.gap_m), 0.5f * min_depth)
          : 0.0f;

  // Entering direction (the way the occluder moves), image coordinates, y down.
  static constexpr double kBase[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  const double tilt = (2 * tilt_draw - 1) * options_.max_tilt_deg * M_PI / 180.0;
  const double dx = kBase[side][0] * std::cos(tilt) - kBase[side][1] * std::sin(tilt);
  const double dy = kBase[side][0] * std::sin(tilt) + kBase[side][1] * std::cos(tilt);
  const auto along = [&](uint32_t index) {
    const int x = static_cast<int>(index % width), y = static_cast<int>(index / width);
    return static_cast<float>(dx * x + dy * y);
  };
  const auto perp = [&](uint32_t index) {
    const int x = static_cast<int>(index % width), y = static_cast<int>(index / width);
    return static_cast<float>(-dy * x + dx * y);
  };
  const auto key = [&](uint32_t index) {
    return (static_cast<uint64_t>(OrderedBits(along(index))) << 32) | index;
  };

  // The band across the entering direction the occluder covers (everything for an edge).
  bool banded = options_.shape == Options::Shape::kBox;
  float centre = 0, half_width = std::numeric_limits<float>::infinity();
  if (banded) {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (uint32_t p : pixels) {
      lo = std::min(lo, perp(p));
      hi = std::max(hi, perp(p));
    }
    half_width = static_cast<float>(options_.box_width * (hi - lo) / 2);
    centre = lo + half_width + static_cast<float>(box_draw) * (hi - lo - 2 * half_width);
    std::vector<float>& distances = scratch.distances;
    distances.resize(n);
    for (size_t i = 0; i < n; ++i) distances[i] = std::fabs(perp(pixels[i]) - centre);
    // Too narrow to hold k pixels: widen it to the k-th nearest.
    std::nth_element(distances.begin(), distances.begin() + (k - 1), distances.end());
    half_width = std::max(half_width, distances[k - 1]);
  }
  const auto in_band = [&](uint32_t index) {
    return !banded || std::fabs(perp(index) - centre) <= half_width;
  };

  std::vector<uint64_t>& keys = scratch.keys;
  keys.clear();
  for (uint32_t p : pixels)
    if (in_band(p)) keys.push_back(key(p));
  std::nth_element(keys.begin(), keys.begin() + (k - 1), keys.end());
  const uint64_t last = keys[k - 1];  // the k-th hidden object pixel

  const PixelRect region = perturb_internal::Expand(object, options_.margin_px, width, height);
  PixelRect drawn_rect{width, 0, height, 0};
  size_t drawn = 0, hidden = 0;
  for (int y = region.y_begin; y < region.y_end; ++y) {
    for (int x = region.x_begin; x < region.x_end; ++x) {
      const uint32_t index = static_cast<uint32_t>(static_cast<size_t>(y) * width + x);
      if (!in_band(index)) continue;
      const uint64_t kk = key(index);
      const bool on_object = view->mask[index] != 0;
      if (on_object) {
        if (kk > last) continue;
        ++hidden;
      } else {
        const float d = view->depth[index];
        if (kk >= last || (d > 0.0f && d <= occluder_depth)) continue;
      }
      view->depth[index] = occluder_depth;
      view->mask[index] = 0;
      std::memcpy(view->rgb.data() + 3 * static_cast<size_t>(index), options_.color.data(), 3);
      ++drawn;
      drawn_rect.x_begin = std::min(drawn_rect.x_begin, x);
      drawn_rect.x_end = std::max(drawn_rect.x_end, x + 1);
      drawn_rect.y_begin = std::min(drawn_rect.y_begin, y);
      drawn_rect.y_end = y + 1;
    }
  }
  if (occluder_depth > 0.0f && drawn > 0) {
    perturb_internal::SetRect(perturb_internal::Union(perturb_internal::RectOf(*view), drawn_rect),
                              view);
  }
  finish(static_cast<double>(hidden) / n, occluder_depth, drawn);
}

}  // namespace evalrun
