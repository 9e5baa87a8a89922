#pragma once

// Render-and-compare verification (Wang et al. 2014, sec. 3.5): the recognised model is
// re-rendered at the final pose and the rendering is compared with the observed object by a
// geometric and a photometric difference; a hypothesis that differs too much is rejected as a
// false positive. The paper gives no formula; ours (both parts in [0, 1], higher is better):
//  - geometric: of the pixels in the rendered or the observed object mask, the share where
//    both have depth within depth_tolerance_mm of each other (an intersection over union of
//    the two surfaces, not just of their silhouettes);
//  - photometric: of those agreeing pixels, the share whose chromaticity (r, g of r+g+b
//    normalised colour: brightness cancels, so the renderer's lighting need not match the
//    scene's) differs by less than colour_tolerance; pixels too dark for a stable chromaticity
//    (r+g+b < 30 in either image) count as agreeing;
//  - score = geometric_weight * geometric + (1 - geometric_weight) * photometric.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "config/check.h"
#include "render/renderer.h"

namespace evalrun {

struct RenderCompareOptions {
  bool enabled = false;
  double depth_tolerance_mm = 15;
  double colour_tolerance = 0.06;
  double geometric_weight = 0.5;
  double min_score = 0;  // 0: record the score, never reject

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled,
      "re-render the predicted model at the final pose and compare it with the observation "
      "(the VCSH paper's verification; rendered test views only)");
    v("depth_tolerance_mm", depth_tolerance_mm,
      "a pixel agrees geometrically when both depths are within this, millimetres");
    v("colour_tolerance", colour_tolerance,
      "an agreeing pixel agrees photometrically when its chromaticities (r, g of normalised "
      "rgb) differ by less than this");
    v("geometric_weight", geometric_weight,
      "weight of the geometric part in the score; the photometric part gets the rest");
    v("min_score", min_score, "reject hypotheses scoring below this; 0 records, never rejects");
  }
  void Check() const {
    CheckPositive("depth_tolerance_mm", depth_tolerance_mm);
    CheckRange("colour_tolerance", colour_tolerance, 1e-6, 2);
    CheckRange("geometric_weight", geometric_weight, 0, 1);
    CheckRange("min_score", min_score, 0, 1);
  }
};

struct RenderComparison {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double geometric = kNaN;
  double photometric = kNaN;
  double score = kNaN;  // NaN: nothing to compare (both masks empty)
  size_t union_pixels = 0;
  bool accepted = true;
};

// Compares the observed view under `observed_mask` (its object: non-zero) with hypotheses,
// the model rendered at poses (their own masks; only pixels inside a hypothesis's covered
// rectangle x_begin..y_end are read, as RenderedView promises). Views must have the same size.
// The observed mask's bounding box is found once, so scoring many hypotheses against one
// observation (pose.render_refine) reads only the pixels either can cover. Keeps references.
class RenderComparer {
 public:
  RenderComparer(const RenderedView& observed, const std::vector<uint8_t>& observed_mask,
                 const RenderCompareOptions& options);
  RenderComparison Compare(const RenderedView& hypothesis) const;
  // The same for a view whose covered rectangle may not be set (one built by hand): its
  // mask's box is found by reading the whole mask.
  RenderComparison CompareAnyView(const RenderedView& hypothesis) const;

 private:
  RenderComparison CompareWithin(const RenderedView& hypothesis, int x_begin, int x_end,
                                 int y_begin, int y_end) const;
  const RenderedView& observed_;
  const std::vector<uint8_t>& observed_mask_;
  const RenderCompareOptions& options_;
  int x_begin_ = 0, x_end_ = 0, y_begin_ = 0, y_end_ = 0;  // the observed mask's box
};

// One comparison (RenderComparer::CompareAnyView: trusts no covered rectangle). Pure.
RenderComparison CompareRendering(const RenderedView& observed,
                                  const std::vector<uint8_t>& observed_mask,
                                  const RenderedView& hypothesis,
                                  const RenderCompareOptions& options);

}  // namespace evalrun
