#pragma once

#include <array>
#include <cstdint>

#include "perturb/perturbation.h"

namespace evalrun {

// `occlusion`: an occluder in front of the object hides a given fraction of its visible
// pixels. It enters the image from one side (left, right, top, bottom, or one of them at
// random) moving across the object, either as a board with a straight edge (shape "edge") or
// as a bar of limited width (shape "box", box_width of the object's extent across the entering
// direction, at a random position across it; widened when too narrow to reach the fraction).
// The entering direction can be tilted by up to max_tilt_deg (random), tilting the edge.
// The hidden set is exact: the object's pixels are ordered by their coordinate along the
// entering direction (ties in scan order) and the first round(fraction * N) are hidden, so the
// achieved fraction is within 0.5 / N of the request. CCH (Ekvall et al. 2003) tested 5..50 %
// occlusion; fractions up to 0.9 are accepted.
//   depth: the occluder is a fronto-parallel board at (nearest visible object depth - gap_m),
//          at least half that depth; it is drawn over the object and, within margin_px of the
//          object's bounding box, over everything farther away (background included), so a
//          segmenter sees it as a separate surface in front;
//   rgb:   the occluder's colour `color` on its pixels;
//   mask:  0 on occluded pixels (mask = the object's remaining visible pixels);
//   rectangle: grown to include the occluder.
// Record: "fraction" (achieved), "side" (0 left, 1 right, 2 top, 3 bottom: where it enters
// from), "depth_m" (occluder depth), "pixels" (occluder pixels drawn).
struct OcclusionOptions {
  enum class Side { kRandom, kLeft, kRight, kTop, kBottom };
  enum class Shape { kEdge, kBox };
  double fraction = 0.25;
  Side side = Side::kRandom;
  Shape shape = Shape::kEdge;
  double box_width = 0.5;
  double max_tilt_deg = 0.0;
  double gap_m = 0.05;
  int margin_px = 10;
  std::array<uint8_t, 3> color{96, 96, 96};

  template <class V>
  void VisitFields(V& v) {
    v("fraction", fraction, "fraction of the object's visible pixels to hide");
    v("side", side, "where the occluder enters from",
      {{"random", Side::kRandom},
       {"left", Side::kLeft},
       {"right", Side::kRight},
       {"top", Side::kTop},
       {"bottom", Side::kBottom}});
    v("shape", shape, "edge: a board with a straight edge; box: a bar of limited width",
      {{"edge", Shape::kEdge}, {"box", Shape::kBox}});
    v("box_width", box_width, "box: width across the entering direction, fraction of the object");
    v("max_tilt_deg", max_tilt_deg, "random tilt of the entering direction, up to degrees");
    v("gap_m", gap_m, "distance in front of the object's nearest visible point, metres");
    v("margin_px", margin_px, "how far the occluder reaches past the object's bounding box, px");
    v("color", color, "occluder colour, 8-bit RGB");
  }
  void Check() const {
    CheckRange("fraction", fraction, 0, 0.9);
    CheckRange("box_width", box_width, 0.01, 1);
    CheckRange("max_tilt_deg", max_tilt_deg, 0, 45);
    CheckRange("gap_m", gap_m, 0, 100);
    CheckRange("margin_px", margin_px, 0, 16384);
  }
};

class Occlusion : public PerturbationWithOptions<OcclusionOptions> {
 public:
  static constexpr const char* kType = "occlusion";
  explicit Occlusion(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
