#include "pose/render_compare.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace evalrun {
namespace {

// Below this r+g+b the chromaticity is noise.
constexpr int kMinBrightness = 30;

}  // namespace

RenderComparison CompareRendering(const RenderedView& observed,
                                  const std::vector<uint8_t>& observed_mask,
                                  const RenderedView& hypothesis,
                                  const RenderCompareOptions& options) {
  const size_t pixels = static_cast<size_t>(observed.intrinsics.width) * observed.intrinsics.height;
  EVALRUN_CHECK(hypothesis.intrinsics.width == observed.intrinsics.width &&
                    hypothesis.intrinsics.height == observed.intrinsics.height &&
                    observed_mask.size() == pixels && hypothesis.mask.size() == pixels &&
                    observed.depth.size() == pixels && hypothesis.depth.size() == pixels,
                "CompareRendering: views of different sizes");
  const double tolerance_m = options.depth_tolerance_mm / 1000.0;
  size_t union_pixels = 0, geometric = 0, photometric = 0;
  for (size_t i = 0; i < pixels; ++i) {
    const bool seen = observed_mask[i] != 0, drawn = hypothesis.mask[i] != 0;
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

}  // namespace evalrun
