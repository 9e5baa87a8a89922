// The corruption suite's new perturbations: each measured by what it achieved.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "perturb/flying_pixels.h"
#include "perturb/holes.h"
#include "perturb/jpeg.h"
#include "perturb/motion_blur.h"
#include "perturb/outliers.h"
#include "perturb/test_views.h"

namespace evalrun {
namespace {

using testing::FacingPlane;
using testing::RenderPrimitive;

size_t ObjectDepthPixels(const RenderedView& view) {
  size_t n = 0;
  for (size_t i = 0; i < view.depth.size(); ++i) n += view.mask[i] > 0 && view.depth[i] > 0.0f;
  return n;
}

TEST(HolesTest, TheRequestedShareOfTheObjectIsLostInBlobs) {
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.8));
  const size_t object = ObjectDepthPixels(clean);
  ASSERT_GT(object, 5000u);
  for (double fraction : {0.05, 0.2, 0.5}) {
    RenderedView view = clean;
    PerturbationRecord record;
    Rng rng(3);
    Holes({fraction, 10}).Apply(&view, &record, rng);
    const double lost = 1.0 - static_cast<double>(ObjectDepthPixels(view)) / object;
    // One disc may overshoot the target by at most its area.
    EXPECT_GE(lost, fraction - 1e-9) << fraction;
    EXPECT_LT(lost, fraction + 3.2 * 15 * 15 / object + 1e-9) << fraction;
    EXPECT_NEAR(record.values["fraction"], lost, 1e-12);
    // Blobs, not salt: far fewer holes than lost pixels.
    EXPECT_LT(record.values["holes"] * 20, lost * object) << fraction;
    EXPECT_EQ(view.mask, clean.mask);
    EXPECT_EQ(view.rgb, clean.rgb);
    for (size_t i = 0; i < view.depth.size(); ++i)
      ASSERT_TRUE(view.depth[i] == clean.depth[i] || view.depth[i] == 0.0f);
  }
  // The same seed, the same holes.
  RenderedView a = clean, b = clean;
  PerturbationRecord ra, rb;
  Rng r1(9), r2(9);
  Holes({0.3, 6}).Apply(&a, &ra, r1);
  Holes({0.3, 6}).Apply(&b, &rb, r2);
  EXPECT_EQ(a.depth, b.depth);
}

TEST(FlyingPixelsTest, EdgePixelsGetDepthsBetweenTheSurfaces) {
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.8));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(5);
  FlyingPixels({1.0, 20, 0.3}).Apply(&view, &record, rng);
  // Every pixel of the face's outline flies (probability 1), behind its own depth and at most
  // the trail behind it; nothing else moves.
  EXPECT_GT(record.values["edge_pixels"], 200);
  EXPECT_EQ(record.values["pixels"], record.values["edge_pixels"]);
  size_t moved = 0;
  for (size_t i = 0; i < view.depth.size(); ++i) {
    if (view.depth[i] == clean.depth[i]) continue;
    ++moved;
    ASSERT_GT(clean.depth[i], 0.0f);
    ASSERT_GE(view.depth[i], clean.depth[i]);
    ASSERT_LE(view.depth[i], clean.depth[i] + 0.3f + 1e-6f);
  }
  EXPECT_LE(moved, static_cast<size_t>(record.values["pixels"]));
  EXPECT_GT(moved, static_cast<size_t>(0.9 * record.values["pixels"]));
  EXPECT_EQ(view.mask, clean.mask);
  // Half the chance, about half the pixels; no trail and nothing behind: no edges at all.
  RenderedView half = clean;
  PerturbationRecord half_record;
  Rng rng2(5);
  FlyingPixels({0.5, 20, 0.3}).Apply(&half, &half_record, rng2);
  EXPECT_NEAR(half_record.values["pixels"] / half_record.values["edge_pixels"], 0.5, 0.1);
  RenderedView none = clean;
  PerturbationRecord none_record;
  Rng rng3(5);
  FlyingPixels({1.0, 20, 0.0}).Apply(&none, &none_record, rng3);
  EXPECT_EQ(none_record.values["edge_pixels"], 0);
  EXPECT_EQ(none.depth, clean.depth);
}

TEST(JpegTest, LowerQualityLowerPsnrAndOnlyColourChanges) {
  const RenderedView clean = RenderPrimitive("torus_green", FacingPlane(0.6));
  double previous = 100;
  for (int quality : {100, 75, 50, 20, 5}) {
    RenderedView view = clean;
    PerturbationRecord record;
    Rng rng(1);
    Jpeg({quality}).Apply(&view, &record, rng);
    const double psnr = record.values["psnr_db"];
    EXPECT_LT(psnr, previous) << quality;
    EXPECT_GT(psnr, 20) << quality;  // still the same picture
    previous = psnr;
    EXPECT_EQ(view.depth, clean.depth);
    EXPECT_EQ(view.mask, clean.mask);
    if (quality <= 50) {
      EXPECT_NE(view.rgb, clean.rgb);
    }
  }
  EXPECT_LT(previous, 40);  // quality 5 shows
}

// Coding only the blocks around the object must give what coding the whole image gives: a
// lit pixel in the far corner makes the whole image the coded rectangle.
TEST(JpegTest, CodingTheObjectsBlocksEqualsCodingTheWholeImage) {
  const RenderedView clean = RenderPrimitive("torus_green", FacingPlane(0.6));
  const int w = clean.width();
  // Every quality: at some, libjpeg decodes a black block as 1 (its DC step does not divide
  // the black level), and then the whole image must be coded.
  for (int quality = 1; quality <= 100; ++quality) {
    RenderedView cropped = clean, whole = clean;
    whole.rgb[0] = 1;
    PerturbationRecord cropped_record, whole_record;
    Rng rng(1);
    Jpeg({quality}).Apply(&cropped, &cropped_record, rng);
    Jpeg({quality}).Apply(&whole, &whole_record, rng);
    size_t differ = 0;
    for (int y = 32; y < clean.height(); ++y)
      for (int x = 32; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          const size_t i = 3 * (static_cast<size_t>(y) * w + x) + c;
          differ += cropped.rgb[i] != whole.rgb[i];
        }
    ASSERT_EQ(differ, 0u) << "quality " << quality;
    if (quality <= 90) {
      EXPECT_NE(cropped.rgb, clean.rgb) << quality;  // it did code the object
    }
  }
  // A black image is not coded at all.
  RenderedView black = clean;
  std::fill(black.rgb.begin(), black.rgb.end(), uint8_t{0});
  const std::vector<uint8_t> before = black.rgb;
  PerturbationRecord black_record;
  Rng rng(1);
  Jpeg({30}).Apply(&black, &black_record, rng);
  EXPECT_EQ(black.rgb, before);
  EXPECT_EQ(black_record.values["psnr_db"], 99);
  // At quality 70 black comes back as 1 everywhere: 10 log10(255^2 / 1) dB.
  Jpeg({70}).Apply(&black, &black_record, rng);
  EXPECT_TRUE(std::all_of(black.rgb.begin(), black.rgb.end(), [](uint8_t v) { return v == 1; }));
  EXPECT_NEAR(black_record.values["psnr_db"], 20 * std::log10(255.0), 1e-9);
}

TEST(OutliersTest, SpuriousReturnsAroundTheObjectWithinTheRange) {
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.8));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(11);
  Outliers({0.05, 0.2, 20}).Apply(&view, &record, rng);
  const size_t object = ObjectDepthPixels(clean);
  EXPECT_NEAR(record.values["pixels"], std::lround(0.05 * object), 0.5);
  size_t changed = 0;
  for (size_t i = 0; i < view.depth.size(); ++i) {
    if (view.depth[i] == clean.depth[i]) continue;
    ++changed;
    ASSERT_GE(view.depth[i], 0.8f - 0.2f - 1e-3f);
    ASSERT_LE(view.depth[i], 0.8f + 0.2f + 1e-3f);
  }
  // Some draws land on the same pixel; nearly all are distinct.
  EXPECT_GT(changed, static_cast<size_t>(0.9 * record.values["pixels"]));
  EXPECT_EQ(view.mask, clean.mask);
  EXPECT_TRUE(testing::RectangleHoldsCoverage(view));
  // Off the object too: the rectangle grew.
  EXPECT_LE(view.x_begin, clean.x_begin);
  EXPECT_GE(view.x_end, clean.x_end);
}

TEST(MotionBlurTest, ASmearAlongTheDirectionOnly) {
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.8));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(1);
  MotionBlur({15, 0}).Apply(&view, &record, rng);
  EXPECT_EQ(view.depth, clean.depth);
  EXPECT_EQ(view.mask, clean.mask);
  // Horizontal: the face's colour bleeds left and right of it, not above or below.
  const int w = clean.width(), mid_y = (clean.y_begin + clean.y_end) / 2;
  const int mid_x = (clean.x_begin + clean.x_end) / 2;
  const auto red = [&](const RenderedView& v, int x, int y) {
    return v.rgb[3 * (static_cast<size_t>(y) * w + x)];
  };
  ASSERT_EQ(red(clean, clean.x_begin - 3, mid_y), 0);
  EXPECT_GT(red(view, clean.x_begin - 3, mid_y), 40);
  EXPECT_EQ(red(view, mid_x, clean.y_begin - 3), red(clean, mid_x, clean.y_begin - 3));
  // The per-pixel definition, border clamping included, on a noisy image at an angle.
  RenderedView noisy = clean;
  Rng noise(7);
  for (uint8_t& v : noisy.rgb) v = static_cast<uint8_t>(noise() & 0xff);
  // The black background of `clean` is skipped: it must not show.
  for (const RenderedView* input : {static_cast<const RenderedView*>(&noisy), &clean}) {
    for (const double angle : {0.0, 30.0, 100.0})
      for (const double length : {4.0, 25.0}) {
        RenderedView blurred = *input;
        MotionBlur({length, angle}).Apply(&blurred, &record, rng);
        const int n = static_cast<int>(std::lround(length));
        const double a = angle * M_PI / 180;
        for (int y = 0; y < clean.height(); y += 7)
          for (int x = 0; x < w; x += 5) {
            int sum[3] = {0, 0, 0};
            for (int s = 0; s < n; ++s) {
              const double t = (s - 0.5 * (n - 1)) * (length - 1) / (n - 1);
              const int sx =
                  std::clamp(x + static_cast<int>(std::lround(t * std::cos(a))), 0, w - 1);
              const int sy = std::clamp(y - static_cast<int>(std::lround(t * std::sin(a))), 0,
                                        clean.height() - 1);
              for (int c = 0; c < 3; ++c)
                sum[c] += input->rgb[3 * (static_cast<size_t>(sy) * w + sx) + c];
            }
            for (int c = 0; c < 3; ++c)
              ASSERT_EQ(blurred.rgb[3 * (static_cast<size_t>(y) * w + x) + c], (sum[c] + n / 2) / n)
                  << "angle " << angle << " length " << length << " at " << x << "," << y;
          }
      }
  }
  // A length of 1 is the identity.
  RenderedView same = clean;
  MotionBlur({1, 30}).Apply(&same, &record, rng);
  EXPECT_EQ(same.rgb, clean.rgb);
}

}  // namespace
}  // namespace evalrun
