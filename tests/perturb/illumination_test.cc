#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "geometry/view_sampling.h"
#include "perturb/colour_adjust.h"
#include "perturb/illumination.h"
#include "perturb/lighting.h"
#include "perturb/test_views.h"

namespace evalrun {
namespace {

using testing::FacingPlane;
using testing::HueDegrees;
using testing::RenderPrimitive;

RenderedView IlluminatedAt(const RenderedView& clean, double lux, uint64_t seed = 1) {
  IlluminationOptions options;
  options.lux = lux;
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(seed);
  Illumination(options).Apply(&view, &record, rng);
  return view;
}

double MeanOverMask(const RenderedView& view, const std::vector<uint8_t>& mask) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    sum += view.rgb[3 * i] + view.rgb[3 * i + 1] + view.rgb[3 * i + 2];
    n += 3;
  }
  return sum / n;
}

TEST(IlluminationTest, TransferCurvesInvertEachOther) {
  for (int v = 0; v < 256; ++v) EXPECT_NEAR(255 * LinearToSrgb(SrgbToLinear(v / 255.0)), v, 1e-9);
}

TEST(IlluminationTest, BrightnessGrowsWithLux) {
  // A shaded sphere: mid-tones that keep growing after the highlights saturate.
  const RenderedView clean =
      RenderPrimitive("sphere_white", CamFromModelForView(ViewPoint{0, 0.3, 0.5, 0}));
  double previous = -1;
  for (double lux : {10.0, 20.0, 50.0, 100.0, 150.0, 230.0, 400.0, 700.0}) {
    const double mean = MeanOverMask(IlluminatedAt(clean, lux), clean.mask);
    EXPECT_GT(mean, previous + 1.0) << lux;
    previous = mean;
    std::printf("illumination: %5.0f lux -> mean object level %.1f (clean %.1f)\n", lux, mean,
                MeanOverMask(clean, clean.mask));
  }
}

TEST(IlluminationTest, ReferenceLuxReproducesTheRenderingWithinNoise) {
  const RenderedView clean =
      RenderPrimitive("sphere_white", CamFromModelForView(ViewPoint{0, 0.3, 0.5, 0}));
  const RenderedView view = IlluminatedAt(clean, 230);
  double object_diff = 0, all_diff = 0;
  size_t object_n = 0;
  for (size_t i = 0; i < view.rgb.size(); ++i) {
    const double d = std::fabs(static_cast<double>(view.rgb[i]) - clean.rgb[i]);
    all_diff += d;
    if (clean.mask[i / 3]) {
      object_diff += d;
      ++object_n;
    }
  }
  object_diff /= object_n;
  all_diff /= view.rgb.size();
  EXPECT_LT(object_diff, 2.0);
  EXPECT_LT(all_diff, 2.0);
  EXPECT_GT(all_diff, 0.0);  // but there is noise
  std::printf("illumination at 230 lux: mean |diff| object %.2f, whole image %.2f levels\n",
              object_diff, all_diff);
}

TEST(IlluminationTest, DarkIsNoisyAndBrightSaturates) {
  const RenderedView clean = RenderPrimitive("plane_white", FacingPlane(0.6));
  PerturbationRecord record;
  Rng rng(1);
  IlluminationOptions options;
  options.lux = 700;
  RenderedView bright = clean;
  Illumination(options).Apply(&bright, &record, rng);
  // The white face: every value saturated.
  EXPECT_EQ(MeanOverMask(bright, clean.mask), 255.0);
  EXPECT_GT(record.values["saturated_fraction"], 0.0);
  // 10 lux: a white face reaches only sRGB(10/230) = 0.23 of full scale.
  const double dark = MeanOverMask(IlluminatedAt(clean, 10), clean.mask);
  EXPECT_NEAR(dark, 255 * LinearToSrgb(10.0 / 230.0), 3.0);
}

// Hue statistics over the red face of plane_red: circular mean and standard deviation.
struct HueStats {
  double mean = 0, sigma = 0;
};
HueStats HueOf(const RenderedView& view, const std::vector<uint8_t>& mask) {
  double s = 0, c = 0, sum_sq = 0;
  size_t n = 0;
  std::vector<double> hues;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const double h = HueDegrees(view.rgb[3 * i], view.rgb[3 * i + 1], view.rgb[3 * i + 2]);
    hues.push_back(h);
    s += std::sin(h * M_PI / 180);
    c += std::cos(h * M_PI / 180);
  }
  HueStats stats;
  stats.mean = std::atan2(s, c) * 180 / M_PI;
  for (double h : hues) {
    double d = h - stats.mean;
    while (d > 180) d -= 360;
    while (d <= -180) d += 360;
    sum_sq += d * d;
    ++n;
  }
  stats.sigma = std::sqrt(sum_sq / n);
  return stats;
}

TEST(IlluminationTest, HueOfASaturatedColourIsStableIndoorsAndNotInTheDark) {
  for (const char* id : {"plane_red", "plane_green"}) {
    const RenderedView clean = RenderPrimitive(id, FacingPlane(0.6));
    const HueStats reference = HueOf(clean, clean.mask);
    EXPECT_LT(reference.sigma, 1e-6);
    double indoor_sigma = 0;
    for (double lux : {150.0, 230.0, 400.0}) {
      const HueStats stats = HueOf(IlluminatedAt(clean, lux), clean.mask);
      EXPECT_NEAR(stats.mean, reference.mean, 2.0) << id << " " << lux;
      EXPECT_LT(stats.sigma, 3.0) << id << " " << lux;
      indoor_sigma = std::max(indoor_sigma, stats.sigma);
      std::printf("illumination %s: %3.0f lux hue mean %6.2f deg, sigma %.2f deg\n", id, lux,
                  stats.mean, stats.sigma);
    }
    // With the exposure fixed, the G and B read noise stays while the red level falls to
    // sRGB(10 / 230) = 0.23 of full scale: the hue spread grows by about 1 / 0.23.
    for (double lux : {10.0, 15.0}) {
      const HueStats stats = HueOf(IlluminatedAt(clean, lux), clean.mask);
      EXPECT_GT(stats.sigma, (lux < 12 ? 3.0 : 2.5) * indoor_sigma) << id << " " << lux;
      std::printf("illumination %s: %3.0f lux hue mean %6.2f deg, sigma %.2f deg\n", id, lux,
                  stats.mean, stats.sigma);
    }
  }
}

TEST(ColourTemperatureTest, WarmLightTintsOrangeAndCoolLightBlue) {
  const Eigen::Vector3d d65ish = BlackbodyLinearSrgb(6500);
  EXPECT_NEAR(d65ish.x() / d65ish.y(), 1.0, 0.1);
  EXPECT_NEAR(d65ish.z() / d65ish.y(), 1.0, 0.15);

  const ColourTemperature neutral({6500, 6500});
  EXPECT_NEAR((neutral.gains() - Eigen::Vector3d::Ones()).norm(), 0.0, 1e-12);
  const ColourTemperature warm({2700, 6500});
  EXPECT_GT(warm.gains().x(), warm.gains().y());
  EXPECT_GT(warm.gains().y(), warm.gains().z());
  const ColourTemperature cool({10000, 6500});
  EXPECT_GT(cool.gains().z(), cool.gains().x());

  // Rendered: a white face (dimmed so nothing clips) under 2700 K light.
  RenderSetup setup;
  setup.cam_from_model = FacingPlane(0.6);
  setup.lighting.ambient *= 0.5;
  setup.lighting.lights[0].intensity *= 0.5;
  PerturbationRecord record;
  Rng rng(0);
  warm.BeforeRender(&setup, &record, rng);
  const RenderedView view = RenderPrimitive("plane_white", setup.cam_from_model, setup.lighting);
  const size_t centre = 3 * (240 * 640 + 320);
  EXPECT_GT(view.rgb[centre], view.rgb[centre + 1]);
  EXPECT_GT(view.rgb[centre + 1], view.rgb[centre + 2]);
  EXPECT_NEAR(view.rgb[centre], 127.5 * warm.gains().x(), 1.5);
  EXPECT_NEAR(record.values["b_gain"], warm.gains().z(), 1e-12);
}

TEST(AmbientRatioTest, MovesLightBetweenAmbientAndLightsKeepingTheSum) {
  RenderSetup setup;
  PerturbationRecord record;
  Rng rng(0);
  AmbientRatio({0.8}).BeforeRender(&setup, &record, rng);
  EXPECT_NEAR(setup.lighting.ambient.mean(), 0.8, 1e-12);
  EXPECT_NEAR(setup.lighting.lights[0].intensity, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(record.values["ratio"], 0.8);
  // A face towards the headlight keeps its brightness; a tilted one gets brighter.
  const Pose facing = FacingPlane(0.6);
  const RenderedView before = RenderPrimitive("plane_white", facing);
  const RenderedView after = RenderPrimitive("plane_white", facing, setup.lighting);
  const size_t centre = 3 * (240 * 640 + 320);
  EXPECT_NEAR(after.rgb[centre], before.rgb[centre], 1);
}

TEST(LightDirectionTest, TurnsDirectionalLights) {
  RenderSetup setup;
  PerturbationRecord record;
  Rng rng(0);
  LightDirection({60, 0, false}).BeforeRender(&setup, &record, rng);
  const Eigen::Vector3d d = setup.lighting.lights[0].direction;
  // From the right (+x) and 60 degrees off the axis: shines towards -x and +z.
  EXPECT_NEAR(d.x(), -std::sin(M_PI / 3), 1e-12);
  EXPECT_NEAR(d.y(), 0, 1e-12);
  EXPECT_NEAR(d.z(), 0.5, 1e-12);
  EXPECT_EQ(record.values["lights"], 1);
  // A sphere lit from the right is brighter on its right half.
  const Pose pose = CamFromModelForView(ViewPoint{0, 0, 0.5, 0});
  const RenderedView view = RenderPrimitive("sphere_white", pose, setup.lighting);
  double left = 0, right = 0;
  for (int y = view.y_begin; y < view.y_end; ++y)
    for (int x = view.x_begin; x < view.x_end; ++x)
      (x < 320 ? left : right) += view.rgb[3 * (static_cast<size_t>(y) * 640 + x)];
  EXPECT_GT(right, 1.5 * left);
}

TEST(ColourAdjustTest, GainGammaAndHueShift) {
  const RenderedView red = RenderPrimitive("plane_red", FacingPlane(0.6));
  const size_t centre = 3 * (240 * 640 + 320);
  ASSERT_EQ(red.rgb[centre], 255);
  PerturbationRecord record;
  Rng rng(0);
  RenderedView view = red;
  HueShift({120}).Apply(&view, &record, rng);
  EXPECT_EQ(view.rgb[centre], 0);
  EXPECT_EQ(view.rgb[centre + 1], 255);
  EXPECT_EQ(view.rgb[centre + 2], 0);
  EXPECT_EQ(view.rgb[0], 0);  // black stays black
  view = red;
  HueShift({30}).Apply(&view, &record, rng);
  EXPECT_NEAR(HueDegrees(view.rgb[centre], view.rgb[centre + 1], view.rgb[centre + 2]), 30, 0.5);
  EXPECT_EQ(view.rgb[centre], 255);  // value and saturation kept
  EXPECT_EQ(view.rgb[centre + 2], 0);
  // Any colour: shifting by +d then -d gives it back (up to rounding).
  RenderedView mixed = red;
  for (size_t i = 0; i < mixed.rgb.size(); ++i) mixed.rgb[i] = static_cast<uint8_t>((i * 37) % 256);
  view = mixed;
  HueShift({75}).Apply(&view, &record, rng);
  const double shifted = HueDegrees(view.rgb[300], view.rgb[301], view.rgb[302]) -
                         HueDegrees(mixed.rgb[300], mixed.rgb[301], mixed.rgb[302]);
  EXPECT_NEAR(std::remainder(shifted, 360.0), 75, 1.5);
  HueShift({-75}).Apply(&view, &record, rng);
  for (size_t i = 0; i < 3000; ++i) ASSERT_NEAR(view.rgb[i], mixed.rgb[i], 2) << i;

  RenderedView grey = red;
  std::fill(grey.rgb.begin(), grey.rgb.end(), 128);
  view = grey;
  Gamma({2.0}).Apply(&view, &record, rng);
  EXPECT_EQ(view.rgb[7], 64);
  view = grey;
  Gain({2.5}).Apply(&view, &record, rng);
  EXPECT_EQ(view.rgb[7], 255);
  EXPECT_DOUBLE_EQ(record.values["saturated_fraction"], 1.0);
  view = grey;
  HueShift({77}).Apply(&view, &record, rng);
  EXPECT_EQ(view.rgb, grey.rgb);  // greys have no hue
}

}  // namespace
}  // namespace evalrun
