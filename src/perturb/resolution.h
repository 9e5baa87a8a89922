#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `resolution`: the view as a sensor with `factor` times larger pixels would see it. The image
// becomes floor(W / factor) x floor(H / factor) (leftover columns and rows at the right and
// bottom are dropped) and the intrinsics change to match, fx' = fx / factor and
// cx' = (cx + 0.5) / factor - 0.5 (pixel centres at integers), so back-projection stays exact;
// nothing is scaled back up, which would invent detail.
//   rgb:   the mean of each factor x factor block (a sensor integrates over its pixel area);
//   depth: depth_mode "nearest" takes the block's centre sample (pixel factor/2, factor/2 of
//          the block), "min" the nearest valid one (never a mix of foreground and background);
//   mask:  that of the pixel the depth came from ("min" with no valid sample: the centre's),
//          so mask and depth stay consistent;
//   rectangle: mapped and re-fitted.
// Record: "width", "height".
struct ResolutionOptions {
  enum class DepthMode { kNearest, kMin };
  int factor = 1;
  DepthMode depth_mode = DepthMode::kNearest;

  template <class V>
  void VisitFields(V& v) {
    v("factor", factor, "integer down-sampling factor (1 = unchanged)");
    v("depth_mode", depth_mode, "how a block's depth is chosen",
      {{"nearest", DepthMode::kNearest}, {"min", DepthMode::kMin}});
  }
  void Check() const { CheckRange("factor", factor, 1, 16); }
};

class Resolution : public PerturbationWithOptions<ResolutionOptions> {
 public:
  static constexpr const char* kType = "resolution";
  explicit Resolution(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
