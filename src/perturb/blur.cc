#include "perturb/blur.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::PixelRect;

namespace {

// The rectangle of pixels with any non-zero channel (empty when the image is black).
PixelRect NonBlackRect(const RenderedView& view) {
  const int w = view.width(), h = view.height();
  const size_t row_bytes = 3 * static_cast<size_t>(w);
  PixelRect r{w, 0, h, 0};
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = view.rgb.data() + y * row_bytes;
    size_t first = 0;
    // Eight bytes at a time: most of a rendering is black background.
    while (first + 8 <= row_bytes) {
      uint64_t chunk;
      std::memcpy(&chunk, row + first, 8);
      if (chunk != 0) break;
      first += 8;
    }
    while (first < row_bytes && row[first] == 0) ++first;
    if (first == row_bytes) continue;
    size_t last = row_bytes;
    while (last >= first + 8) {
      uint64_t chunk;
      std::memcpy(&chunk, row + last - 8, 8);
      if (chunk != 0) break;
      last -= 8;
    }
    while (last > first && row[last - 1] == 0) --last;
    r.x_begin = std::min(r.x_begin, static_cast<int>(first / 3));
    r.x_end = std::max(r.x_end, static_cast<int>((last - 1) / 3) + 1);
    r.y_begin = std::min(r.y_begin, y);
    r.y_end = y + 1;
  }
  return r.empty() ? PixelRect{} : r;
}

struct Scratch {
  std::vector<float> padded;  // one input row with replicated borders
  std::vector<float> rows;    // the horizontal pass, one row per source row
  std::vector<float> acc;
};

}  // namespace

Blur::Blur(const Options& options) : PerturbationWithOptions(options) {
  const double sigma = options_.sigma_px;
  if (sigma <= 0) return;
  const int radius = static_cast<int>(std::ceil(3 * sigma));
  kernel_.resize(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += std::exp(-i * i / (2 * sigma * sigma));
  for (int i = -radius; i <= radius; ++i)
    kernel_[i + radius] = static_cast<float>(std::exp(-i * i / (2 * sigma * sigma)) / sum);
}

void Blur::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  if (kernel_.empty()) return;
  const PixelRect source = NonBlackRect(*view);
  if (source.empty()) return;
  const int w = view->width(), h = view->height();
  const int radius = static_cast<int>(kernel_.size() / 2);
  const PixelRect out = perturb_internal::Expand(source, radius, w, h);
  const int out_w = out.x_end - out.x_begin;
  const size_t row_len = 3 * static_cast<size_t>(out_w);
  const int source_rows = source.y_end - source.y_begin;
  thread_local Scratch scratch;
  scratch.padded.resize(row_len + 6 * static_cast<size_t>(radius));
  scratch.rows.resize(row_len * source_rows);
  scratch.acc.resize(row_len);
  const float* kernel = kernel_.data();
  uint8_t* rgb = view->rgb.data();

  // Horizontal pass over the rows that hold anything.
  for (int sy = 0; sy < source_rows; ++sy) {
    const uint8_t* in = rgb + 3 * static_cast<size_t>(sy + source.y_begin) * w;
    float* pad = scratch.padded.data();
    for (int x = out.x_begin - radius, i = 0; x < out.x_end + radius; ++x, i += 3) {
      const uint8_t* p = in + 3 * std::clamp(x, 0, w - 1);
      pad[i] = p[0];
      pad[i + 1] = p[1];
      pad[i + 2] = p[2];
    }
    // The kernel is symmetric: pairs of taps share one multiply.
    float* dst = scratch.rows.data() + sy * row_len;
    const float* centre = pad + 3 * radius;
    for (size_t i = 0; i < row_len; ++i) dst[i] = kernel[radius] * centre[i];
    for (int k = 1; k <= radius; ++k) {
      const float weight = kernel[radius + k];
      const float* left = centre - 3 * k;
      const float* right = centre + 3 * k;
      for (size_t i = 0; i < row_len; ++i) dst[i] += weight * (left[i] + right[i]);
    }
  }
  // Vertical pass; rows outside the source rows are black, the image border is replicated.
  const auto source_row = [&](int y) -> const float* {
    const int sy = std::clamp(y, 0, h - 1) - source.y_begin;
    return sy < 0 || sy >= source_rows ? nullptr : scratch.rows.data() + sy * row_len;
  };
  for (int y = out.y_begin; y < out.y_end; ++y) {
    float* acc = scratch.acc.data();
    const float* centre = source_row(y);
    if (centre != nullptr) {
      for (size_t i = 0; i < row_len; ++i) acc[i] = kernel[radius] * centre[i];
    } else {
      std::fill_n(acc, row_len, 0.0f);
    }
    for (int k = 1; k <= radius; ++k) {
      const float weight = kernel[radius + k];
      const float* up = source_row(y - k);
      const float* down = source_row(y + k);
      if (up != nullptr && down != nullptr) {
        for (size_t i = 0; i < row_len; ++i) acc[i] += weight * (up[i] + down[i]);
      } else if (up != nullptr || down != nullptr) {
        const float* one = up != nullptr ? up : down;
        for (size_t i = 0; i < row_len; ++i) acc[i] += weight * one[i];
      }
    }
    uint8_t* dst = rgb + 3 * (static_cast<size_t>(y) * w + out.x_begin);
    for (size_t i = 0; i < row_len; ++i)
      dst[i] = static_cast<uint8_t>(std::min(acc[i], 255.0f) + 0.5f);
  }
}

}  // namespace evalrun
