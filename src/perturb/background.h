#pragma once

#include <vector>

#include "perturb/perturbation.h"

namespace evalrun {

// `background`: a cluttered backdrop behind the object in the colour image: every pixel with
// neither depth nor the object's mask (what the renderer leaves empty; a depth dropout on the
// object keeps its colour) takes the colour of its cell in a grid of random
// colour blocks, each cell `cell_px` (drawn per view within the range) square with a random
// offset. For image descriptors (CCH, Ekvall et al. 2003, searched cluttered scenes); depth,
// mask and rectangle are unchanged, so cloud pipelines see the same points. Colours are
// uniform in RGB, scaled by `brightness` [min, max].
// Record: "pixels" (background pixels painted), "cell_px".
struct BackgroundOptions {
  std::vector<double> cell_px{12, 40};
  std::vector<double> brightness{0.2, 1.0};

  template <class V>
  void VisitFields(V& v) {
    v("cell_px", cell_px, "[min, max] side of the colour blocks, pixels (one size per view)");
    v("brightness", brightness, "[min, max] scale of each block's random RGB colour");
  }
  void Check() const;
};

class Background : public PerturbationWithOptions<BackgroundOptions> {
 public:
  static constexpr const char* kType = "background";
  explicit Background(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
