#include <gtest/gtest.h>

#include <cmath>

#include "geometry/view_sampling.h"
#include "perturb/background.h"
#include "perturb/clutter.h"
#include "perturb/test_views.h"

namespace evalrun {
namespace {

using testing::RenderPrimitive;

RenderedView CubeView() {
  return RenderPrimitive("cube_red", CamFromModelForView(ViewPoint{0.4, 0.5, 0.8, 0.0}));
}

TEST(ClutterTest, DrawsDistractorsOfTheGivenColourBesideTheObject) {
  const RenderedView clean = CubeView();
  ASSERT_GT(clean.CountMaskPixels(), 1000u);
  ClutterOptions options;
  options.count = 3;
  options.color_jitter = 0;
  options.ambient = 1;  // unshaded: every distractor pixel has exactly the colour
  const Clutter clutter(options);
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(4);
  clutter.Apply(&view, &record, rng);
  const double drawn = record.values.at("pixels");
  EXPECT_GT(drawn, 300);
  // offset >= 1 object radius beyond the distractor's own: it never hides the object.
  EXPECT_EQ(record.values.at("hidden"), 0);
  EXPECT_EQ(view.CountMaskPixels(), clean.CountMaskPixels());
  size_t changed = 0;
  for (size_t i = 0; i < view.mask.size(); ++i) {
    if (view.depth[i] == clean.depth[i]) continue;
    ++changed;
    EXPECT_GT(view.depth[i], 0.3f);
    EXPECT_EQ(view.mask[i], 0);
    EXPECT_EQ(view.rgb[3 * i + 2], options.color[2]);
  }
  EXPECT_EQ(static_cast<double>(changed), drawn);
  EXPECT_TRUE(testing::RectangleHoldsCoverage(view));
}

TEST(ClutterTest, SphereDepthIsTheRayIntersection) {
  const RenderedView clean = CubeView();
  ClutterOptions options;
  options.count = 1;
  options.shape = ClutterOptions::Shape::kSphere;
  options.size_m = {0.1, 0.1};
  const Clutter clutter(options);
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(9);
  clutter.Apply(&view, &record, rng);
  // The nearest distractor pixel is about one radius in front of its centre: the depth range
  // over the drawn disk is close to the radius (5 cm), as a sphere's is.
  float lo = 1e9f, hi = 0;
  for (size_t i = 0; i < view.depth.size(); ++i)
    if (view.depth[i] != clean.depth[i]) {
      lo = std::min(lo, view.depth[i]);
      hi = std::max(hi, view.depth[i]);
    }
  ASSERT_GT(hi, lo);
  EXPECT_NEAR(hi - lo, 0.05, 0.01);
}

TEST(ClutterTest, SameSeedSameViewAndBadRangesAreRejected) {
  const RenderedView clean = CubeView();
  const Clutter clutter(ClutterOptions{});
  RenderedView a = clean, b = clean;
  PerturbationRecord ra, rb;
  Rng rng_a(3), rng_b(3);
  clutter.Apply(&a, &ra, rng_a);
  clutter.Apply(&b, &rb, rng_b);
  EXPECT_TRUE(testing::SameView(a, b));
  ClutterOptions bad;
  bad.size_m = {0.2, 0.1};
  EXPECT_THROW(bad.Check(), OptionError);
}

TEST(BackgroundTest, PaintsOnlyWhereNothingIsSeenInBlocks) {
  const RenderedView clean = CubeView();
  const Background background(BackgroundOptions{});
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(5);
  background.Apply(&view, &record, rng);
  size_t empty = 0, changes = 0;
  for (size_t i = 0; i < view.mask.size(); ++i) {
    const bool seen = clean.depth[i] > 0 || clean.mask[i] != 0;
    empty += !seen;
    if (seen) {
      for (int k = 0; k < 3; ++k) ASSERT_EQ(view.rgb[3 * i + k], clean.rgb[3 * i + k]);
    }
  }
  EXPECT_EQ(record.values.at("pixels"), static_cast<double>(empty));
  EXPECT_EQ(view.depth, clean.depth);
  EXPECT_EQ(view.mask, clean.mask);
  // Blocks: along the first row the colour changes every cell_px pixels, not at every pixel.
  const int cell = static_cast<int>(record.values.at("cell_px"));
  ASSERT_GE(cell, 12);
  for (int x = 1; x < view.width(); ++x) changes += view.rgb[3 * x] != view.rgb[3 * (x - 1)];
  EXPECT_LE(changes, static_cast<size_t>(view.width() / cell + 1));
  EXPECT_GE(changes, static_cast<size_t>(view.width() / cell / 2));
}

}  // namespace
}  // namespace evalrun
