#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "geometry/view_sampling.h"
#include "perturb/occlusion.h"
#include "perturb/test_views.h"

namespace evalrun {
namespace {

using testing::RenderPrimitive;

struct Measured {
  double fraction = 0;   // object pixels no longer visible / visible before
  bool in_front = true;  // every occluder pixel nearer than the object's nearest point
  bool coloured = true;  // every occluder pixel has the occluder colour
  size_t occluder_pixels = 0;
};

Measured Measure(const RenderedView& clean, const RenderedView& view, const Rgb8& color) {
  Measured m;
  float nearest = std::numeric_limits<float>::infinity();
  size_t visible = 0, hidden = 0;
  for (size_t i = 0; i < clean.mask.size(); ++i) {
    if (!clean.mask[i]) continue;
    ++visible;
    nearest = std::min(nearest, clean.depth[i]);
    hidden += view.mask[i] == 0;
  }
  m.fraction = static_cast<double>(hidden) / visible;
  for (size_t i = 0; i < view.mask.size(); ++i) {
    const bool changed = view.depth[i] != clean.depth[i] || view.mask[i] != clean.mask[i];
    if (!changed) continue;
    ++m.occluder_pixels;
    m.in_front = m.in_front && view.depth[i] > 0.0f && view.depth[i] < nearest && view.mask[i] == 0;
    m.coloured = m.coloured && view.rgb[3 * i] == color[0] && view.rgb[3 * i + 1] == color[1] &&
                 view.rgb[3 * i + 2] == color[2];
  }
  return m;
}

// The achieved fraction is exact to half a pixel, whatever side the occluder enters from.
void CheckFractions(const RenderedView& clean, OcclusionOptions options, const char* what) {
  ASSERT_GT(clean.CountMaskPixels(), 1000u);
  for (double request : {0.1, 0.25, 0.5}) {
    options.fraction = request;
    const Occlusion occlusion(options);
    std::set<int> sides;
    double worst = 0;
    for (uint64_t seed = 0; seed < 100; ++seed) {
      RenderedView view = clean;
      PerturbationRecord record;
      Rng rng(seed);
      occlusion.Apply(&view, &record, rng);
      const Measured m = Measure(clean, view, options.color);
      ASSERT_NEAR(m.fraction, request, 0.01) << what << " seed " << seed;
      ASSERT_DOUBLE_EQ(record.values["fraction"], m.fraction);
      ASSERT_TRUE(m.in_front) << what << " seed " << seed;
      ASSERT_TRUE(m.coloured) << what << " seed " << seed;
      ASSERT_TRUE(testing::RectangleHoldsCoverage(view)) << what << " seed " << seed;
      // The occluder also covers background next to the object.
      ASSERT_GT(m.occluder_pixels, static_cast<size_t>(request * clean.CountMaskPixels()));
      sides.insert(static_cast<int>(record.values["side"]));
      worst = std::max(worst, std::fabs(m.fraction - request));
    }
    if (options.side == OcclusionOptions::Side::kRandom) {
      EXPECT_EQ(sides.size(), 4u);
    }
    std::printf("occlusion %s: request %.2f, worst achieved error %.5f over 100 seeds\n", what,
                request, worst);
  }
}

TEST(OcclusionTest, EdgeHidesTheRequestedFractionInFront) {
  const ViewPoint vp{0.6, 0.5, 0.8, 0};
  CheckFractions(RenderPrimitive("cube_red", CamFromModelForView(vp)), OcclusionOptions{},
                 "edge/cube");
}

TEST(OcclusionTest, TiltedEdgeAndBoxHideTheRequestedFraction) {
  // A torus: a hole with background in it, so the ordering meets gaps.
  const ViewPoint vp{0.2, 0.9, 0.7, 0};
  const RenderedView clean = RenderPrimitive("torus_green", CamFromModelForView(vp));
  OcclusionOptions tilted;
  tilted.max_tilt_deg = 30;
  CheckFractions(clean, tilted, "tilted/torus");
  OcclusionOptions box;
  box.shape = OcclusionOptions::Shape::kBox;
  box.box_width = 0.3;
  CheckFractions(clean, box, "box/torus");
}

TEST(OcclusionTest, EntersFromTheRequestedSide) {
  const RenderedView clean = RenderPrimitive("plane_white", testing::FacingPlane(0.6));
  const int x_mid = (clean.x_begin + clean.x_end) / 2, y_mid = (clean.y_begin + clean.y_end) / 2;
  const size_t w = clean.width();
  struct Case {
    OcclusionOptions::Side side;
    int x, y;  // a pixel that must be hidden at 25 %
  };
  for (const Case& c : {Case{OcclusionOptions::Side::kLeft, clean.x_begin + 2, y_mid},
                        Case{OcclusionOptions::Side::kRight, clean.x_end - 3, y_mid},
                        Case{OcclusionOptions::Side::kTop, x_mid, clean.y_begin + 2},
                        Case{OcclusionOptions::Side::kBottom, x_mid, clean.y_end - 3}}) {
    OcclusionOptions options;
    options.side = c.side;
    RenderedView view = clean;
    PerturbationRecord record;
    Rng rng(0);
    Occlusion(options).Apply(&view, &record, rng);
    EXPECT_EQ(view.mask[c.y * w + c.x], 0) << static_cast<int>(c.side);
    EXPECT_EQ(view.mask[y_mid * w + x_mid], 255) << static_cast<int>(c.side);
    EXPECT_NEAR(record.values["depth_m"], 0.6 - 0.05, 1e-4);
  }
}

TEST(OcclusionTest, ZeroFractionAndEmptyViewsAreUnchanged) {
  const RenderedView clean = RenderPrimitive("plane_white", testing::FacingPlane(0.6));
  OcclusionOptions options;
  options.fraction = 0;
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(0);
  Occlusion(options).Apply(&view, &record, rng);
  EXPECT_TRUE(testing::SameView(view, clean));
  EXPECT_EQ(record.values["fraction"], 0.0);

  RenderedView empty = RenderPrimitive("plane_white", testing::FacingPlane(-1.0));  // behind
  ASSERT_EQ(empty.CountMaskPixels(), 0u);
  RenderedView copy = empty;
  Occlusion(OcclusionOptions{}).Apply(&copy, &record, rng);
  EXPECT_TRUE(testing::SameView(copy, empty));
}

TEST(OcclusionTest, AnOccluderNeverCoversSomethingNearer) {
  // A second occluder entering from the other side stays behind the first where they overlap.
  const RenderedView clean = RenderPrimitive("plane_white", testing::FacingPlane(0.6));
  OcclusionOptions first;
  first.side = OcclusionOptions::Side::kLeft;
  first.fraction = 0.5;
  first.gap_m = 0.2;
  first.color = {255, 0, 0};
  OcclusionOptions second;
  second.side = OcclusionOptions::Side::kRight;
  second.fraction = 0.5;  // of what is still visible
  second.margin_px = 400;
  second.color = {0, 0, 255};
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(0);
  Occlusion(first).Apply(&view, &record, rng);
  const RenderedView after_first = view;
  Occlusion(second).Apply(&view, &record, rng);
  for (size_t i = 0; i < view.depth.size(); ++i) {
    if (after_first.rgb[3 * i] == 255 && after_first.rgb[3 * i + 1] == 0 &&
        after_first.mask[i] == 0 && after_first.depth[i] > 0) {
      ASSERT_EQ(view.depth[i], after_first.depth[i]);
    }
  }
  EXPECT_NEAR(Measure(clean, view, {0, 0, 0}).fraction, 0.75, 0.01);
}

}  // namespace
}  // namespace evalrun
