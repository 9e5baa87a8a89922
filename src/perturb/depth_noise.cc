#include "perturb/depth_noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perturb/fast_random.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::FastRng;

void DepthNoise::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  FastRng fast = FastRng::From(rng);
  const float sigma = static_cast<float>(options_.sigma_mm * 1e-3);
  constexpr float kMinDepth = 1e-3f;
  const int w = view->width();
  // One normal per pixel of the rectangle (covered or not) keeps the loop branch-free.
  thread_local std::vector<float> normals;
  normals.resize(static_cast<size_t>(std::max(0, view->x_end - view->x_begin)));
  double sum_sq = 0;
  size_t count = 0;
  for (int y = view->y_begin; y < view->y_end; ++y) {
    perturb_internal::FillNormals(fast, normals.data(), normals.size());
    float* depth = view->depth.data() + static_cast<size_t>(y) * w + view->x_begin;
    for (size_t i = 0; i < normals.size(); ++i) {
      if (!(depth[i] > 0.0f)) continue;
      const float noisy = std::max(kMinDepth, depth[i] + sigma * normals[i]);
      const double delta = static_cast<double>(noisy) - depth[i];
      sum_sq += delta * delta;
      ++count;
      depth[i] = noisy;
    }
  }
  record->Set("sigma_mm", count > 0 ? 1e3 * std::sqrt(sum_sq / count) : 0.0);
  record->Set("pixels", static_cast<double>(count));
}

}  // namespace evalrun
