#include "pose/render_compare.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace evalrun {
namespace {

// Below this r+g+b the chromaticity is noise.
constexpr int kMinBrightness = 30;

}  // namespace

RenderComparer::RenderComparer(const RenderedView& observed,
                               const std::vector<uint8_t>& observed_mask,
                               const RenderCompareOptions& options)
    : observed_(observed), observed_mask_(observed_mask), options_(options) {
  const int width = observed.intrinsics.width, height = observed.intrinsics.height;
  EVALRUN_CHECK(observed_mask.size() == static_cast<size_t>(width) * height &&
                    observed.depth.size() == observed_mask.size() &&
                    observed.rgb.size() == 3 * observed_mask.size(),
                "RenderComparer: observed buffers of different sizes");
  x_begin_ = width, y_begin_ = height;
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = &observed_mask[static_cast<size_t>(y) * width];
    for (int x = 0; x < width; ++x)
      if (row[x] != 0) {
        x_begin_ = std::min(x_begin_, x), x_end_ = std::max(x_end_, x + 1);
        y_begin_ = std::min(y_begin_, y), y_end_ = y + 1;
      }
  }
}

RenderComparison RenderComparer::Compare(const RenderedView& hypothesis) const {
  return CompareWithin(hypothesis, hypothesis.x_begin, hypothesis.x_end, hypothesis.y_begin,
                       hypothesis.y_end);
}

RenderComparison RenderComparer::CompareAnyView(const RenderedView& hypothesis) const {
  const int width = hypothesis.intrinsics.width, height = hypothesis.intrinsics.height;
  EVALRUN_CHECK(hypothesis.mask.size() == static_cast<size_t>(width) * height,
                "CompareRendering: a hypothesis mask of the wrong size");
  int x0 = width, x1 = 0, y0 = height, y1 = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (hypothesis.mask[static_cast<size_t>(y) * width + x] != 0) {
        x0 = std::min(x0, x), x1 = std::max(x1, x + 1);
        y0 = std::min(y0, y), y1 = y + 1;
      }
  return CompareWithin(hypothesis, x0, x1, y0, y1);
}

RenderComparison RenderComparer::CompareWithin(const RenderedView& hypothesis, int hx0, int hx1,
                                               int hy0, int hy1) const {
  const RenderedView& observed = observed_;
  const RenderCompareOptions& options = options_;
  const int width = observed.intrinsics.width;
  const size_t pixels = observed_mask_.size();
  EVALRUN_CHECK(hypothesis.intrinsics.width == width &&
                    hypothesis.intrinsics.height == observed.intrinsics.height &&
                    hypothesis.mask.size() == pixels && hypothesis.depth.size() == pixels,
                "CompareRendering: views of different sizes");
  // The union of both boxes holds every pixel either mask marks.
  const bool drawn_any = hx0 < hx1 && hy0 < hy1;
  const int x0 = drawn_any ? std::min(x_begin_, hx0) : x_begin_;
  const int x1 = drawn_any ? std::max(x_end_, hx1) : x_end_;
  const int y0 = drawn_any ? std::min(y_begin_, hy0) : y_begin_;
  const int y1 = drawn_any ? std::max(y_end_, hy1) : y_end_;
  const double tolerance_m = options.depth_tolerance_mm / 1000.0;
  size_t union_pixels = 0, geometric = 0, photometric = 0;
  for (int y = y0; y < y1; ++y)
    for (size_t i = static_cast<size_t>(y) * width + x0, end = static_cast<size_t>(y) * width + x1;
         i < end; ++i) {
      const bool seen = observed_mask_[i] != 0, drawn = hypothesis.mask[i] != 0;
      if (!seen && !drawn) continue;
      ++union_pixels;
      if (!seen || !drawn) continue;
      const float z_seen = observed.depth[i], z_drawn = hypothesis.depth[i];
      if (!(z_seen > 0 && z_drawn > 0) || std::abs(z_seen - z_drawn) > tolerance_m) continue;
      ++geometric;
      const uint8_t* a = &observed.rgb[3 * i];
      const uint8_t* b = &hypothesis.rgb[3 * i];
      const int sum_a = a[0] + a[1] + a[2], sum_b = b[0] + b[1] + b[2];
      if (sum_a < kMinBrightness || sum_b < kMinBrightness) {
        ++photometric;
        continue;
      }
      const double dr = static_cast<double>(a[0]) / sum_a - static_cast<double>(b[0]) / sum_b;
      const double dg = static_cast<double>(a[1]) / sum_a - static_cast<double>(b[1]) / sum_b;
      if (std::sqrt(dr * dr + dg * dg) < options.colour_tolerance) ++photometric;
    }
  RenderComparison result;
  result.union_pixels = union_pixels;
  if (union_pixels == 0) {
    result.accepted = options.min_score <= 0;
    return result;
  }
  result.geometric = static_cast<double>(geometric) / static_cast<double>(union_pixels);
  result.photometric =
      geometric == 0 ? 0.0 : static_cast<double>(photometric) / static_cast<double>(geometric);
  result.score = options.geometric_weight * result.geometric +
                 (1 - options.geometric_weight) * result.photometric;
  result.accepted = result.score >= options.min_score;
  return result;
}

RenderComparison CompareRendering(const RenderedView& observed,
                                  const std::vector<uint8_t>& observed_mask,
                                  const RenderedView& hypothesis,
                                  const RenderCompareOptions& options) {
  return RenderComparer(observed, observed_mask, options).CompareAnyView(hypothesis);
}

}  // namespace evalrun
