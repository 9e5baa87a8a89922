#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "config/check.h"
#include "preprocess/colour_segmentation.h"

namespace evalrun {
namespace {

constexpr int kWidth = 160, kHeight = 120;

struct Image {
  std::vector<uint8_t> rgb = std::vector<uint8_t>(3 * kWidth * kHeight, 0);
  std::vector<uint8_t> truth = std::vector<uint8_t>(kWidth * kHeight, 0);
  void Set(int x, int y, const Rgb8& c) {
    const size_t i = static_cast<size_t>(y) * kWidth + x;
    for (int k = 0; k < 3; ++k) rgb[3 * i + k] = c[k];
  }
};

// A blue disc (and optionally a small second one) on a red/green checkered background, with
// a fraction `flip` of the pixels swapped to the other side's colour (speckle).
Image Scene(double flip, bool second_disc, uint32_t seed) {
  Image image;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const bool disc =
          std::hypot(x - 60, y - 60) < 30 || (second_disc && std::hypot(x - 135, y - 25) < 10);
      image.truth[static_cast<size_t>(y) * kWidth + x] = disc ? 255 : 0;
      const bool show_disc = u(rng) < flip ? !disc : disc;
      const Rgb8 background = ((x / 8 + y / 8) % 2) ? Rgb8{200, 30, 30} : Rgb8{30, 180, 40};
      image.Set(x, y, show_disc ? Rgb8{30, 50, 210} : background);
    }
  return image;
}

ColourModel Trained(const ColourSegmentationOptions& options) {
  ColourModel model(options);
  const Image clean = Scene(0, false, 1);
  model.Add(clean.rgb, clean.truth);
  return model;
}

size_t Errors(const std::vector<uint8_t>& mask, const std::vector<uint8_t>& truth) {
  size_t errors = 0;
  for (size_t i = 0; i < mask.size(); ++i) errors += (mask[i] != 0) != (truth[i] != 0);
  return errors;
}

TEST(ColourSegmentationTest, LabOfReferenceColours) {
  const Eigen::Vector3f white = RgbToLab({255, 255, 255});
  EXPECT_NEAR(white[0], 100, 0.05);
  EXPECT_NEAR(white[1], 0, 0.05);
  EXPECT_NEAR(white[2], 0, 0.05);
  const Eigen::Vector3f red = RgbToLab({255, 0, 0});  // CIE reference: 53.24, 80.09, 67.20
  EXPECT_NEAR(red[0], 53.24, 0.05);
  EXPECT_NEAR(red[1], 80.09, 0.05);
  EXPECT_NEAR(red[2], 67.20, 0.05);
  EXPECT_NEAR(RgbToLab({0, 0, 0})[0], 0, 1e-3);
}

TEST(ColourSegmentationTest, PosteriorSeparatesTrainedColoursAndUnseenIsBackground) {
  const ColourModel model = Trained({});
  EXPECT_GT(model.Posterior({30, 50, 210}), 0.99f);
  EXPECT_LT(model.Posterior({200, 30, 30}), 0.01f);
  EXPECT_LT(model.Posterior({250, 250, 0}), 0.5f);  // never seen: not foreground
}

// A disc of one colour on a background of a nearby one, both in Gaussian colour noise: the
// posteriors overlap, the threshold errs all over, and the Potts term cleans it up.
Image NoisyScene(double sigma, uint32_t seed) {
  Image image;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const bool disc = std::hypot(x - 60, y - 60) < 30;
      image.truth[static_cast<size_t>(y) * kWidth + x] = disc ? 255 : 0;
      const Rgb8 base = disc ? Rgb8{60, 90, 190} : Rgb8{130, 80, 140};
      Rgb8 c;
      for (int k = 0; k < 3; ++k)
        c[k] = static_cast<uint8_t>(std::clamp(base[k] + noise(rng), 0.0, 255.0));
      image.Set(x, y, c);
    }
  return image;
}

TEST(ColourSegmentationTest, CrfRemovesMostThresholdErrorsInColourNoise) {
  const Image training = NoisyScene(25, 1), test = NoisyScene(25, 7);
  ColourSegmentationOptions options;
  options.min_pixels = 1;
  auto errors = [&](const ColourSegmentationOptions& o) {
    ColourModel model(o);
    model.Add(training.rgb, training.truth);
    return Errors(SegmentByColour(test.rgb, kWidth, kHeight, model).mask, test.truth);
  };
  options.crf = false;
  const size_t threshold_errors = errors(options);
  options.crf = true;
  const size_t contrast_errors = errors(options);
  options.pairwise_form = PairwiseForm::kSquaredDifference;
  options.pairwise_weight = 1;
  const size_t squared_errors = errors(options);
  EXPECT_GT(threshold_errors, 0.03 * kWidth * kHeight);
  EXPECT_LT(contrast_errors, threshold_errors / 4);
  EXPECT_LT(squared_errors, threshold_errors / 4);
  // Without a pairwise weight the CRF is the threshold.
  options.pairwise_weight = 0;
  EXPECT_EQ(errors(options), threshold_errors);
}

TEST(ColourSegmentationTest, ComponentsAreRankedAndSmallOnesDropped) {
  ColourSegmentationOptions options;
  options.crf = false;
  options.min_pixels = 50;
  const Image image = Scene(0, true, 3);
  ColourSegmentation result = SegmentByColour(image.rgb, kWidth, kHeight, Trained(options));
  ASSERT_EQ(result.component_pixels.size(), 2u);
  EXPECT_GT(result.component_pixels[0], result.component_pixels[1]);
  EXPECT_EQ(result.labels[60 * kWidth + 60], 1);
  EXPECT_EQ(result.labels[25 * kWidth + 135], 2);
  options.min_pixels = 400;  // the small disc (~314 px) goes
  result = SegmentByColour(image.rgb, kWidth, kHeight, Trained(options));
  ASSERT_EQ(result.component_pixels.size(), 1u);
  EXPECT_EQ(result.mask[25 * kWidth + 135], 0);
  // Pixels without depth are background whatever their colour.
  std::vector<uint8_t> valid(kWidth * kHeight, 1);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < 60; ++x) valid[static_cast<size_t>(y) * kWidth + x] = 0;
  result = SegmentByColour(image.rgb, kWidth, kHeight, Trained(options), valid);
  EXPECT_EQ(result.mask[60 * kWidth + 40], 0);
  EXPECT_EQ(result.mask[60 * kWidth + 80], 255);
}

TEST(ColourSegmentationTest, CheckRejectsBadOptions) {
  ColourSegmentationOptions options;
  options.threshold = 1.5;
  EXPECT_THROW(options.Check(), OptionError);
  EXPECT_NO_THROW(ColourSegmentationOptions{}.Check());
}

}  // namespace
}  // namespace evalrun
