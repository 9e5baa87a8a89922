#pragma once

// Foreground by colour (Schwarz/Stückler et al., textureless objects, section 2.1): a per-class
// colour model in Lab learned from training images, histogram back-projection of foreground and
// background, a threshold, and optionally a pairwise CRF (Potts term weighted by Lab colour
// difference) solved exactly by graph cut. The paper's unary is a learned linear model over
// back-projection and Gabor responses with weights from a structured SVM; here the unary is
// the back-projected log posterior alone (the objects are textureless: Gabor edges carry little)
// and the two weights are options.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "config/fields.h"
#include "dataset/mesh.h"

namespace evalrun {

enum class PairwiseForm {
  kContrast,  // w exp(-|x_i - x_j|^2 / (2 s^2)): cutting between different colours is cheap
  kSquaredDifference,  // w |x_i - x_j|^2 (x in units of s), as printed in the paper's V_ij
};

struct ColourSegmentationOptions {
  int lightness_bins = 8;  // L* in [0, 100]
  int chroma_bins = 16;    // a* and b* each in [-110, 110]
  double threshold = 0.5;  // posterior P(foreground | colour) above which a pixel is foreground
  double foreground_prior = 0.5;    // P(foreground) of the posterior
  double background_uniform = 0.1;  // share of the background model spread over all colours
  bool crf = true;
  // Measured on a disc in Gaussian colour noise (the CRF test of tests/preprocess): 1,152
  // wrong pixels without the CRF; contrast form w 1 / s 10: 932, w 2 / s 30: 138, w 4 / s 30:
  // 40; squared difference w 1 / s 30: 80. Contrast (the usual GrabCut-style form) keeps cuts on
  // colour edges of real scenes; w 2 / s 30 is the default.
  double pairwise_weight = 2.0;  // w_V
  double contrast_sigma = 30.0;  // s, Lab units
  PairwiseForm pairwise_form = PairwiseForm::kContrast;
  int crf_margin_px = 20;  // the graph covers the thresholded foreground's box grown by this
  int min_pixels = 50;     // foreground components smaller than this are dropped

  template <class V>
  void VisitFields(V& v) {
    v("lightness_bins", lightness_bins, "histogram bins of L* (0..100)");
    v("chroma_bins", chroma_bins, "histogram bins of a* and of b* (-110..110 each)");
    v("threshold", threshold, "posterior P(foreground | colour) above which a pixel is foreground");
    v("foreground_prior", foreground_prior, "prior P(foreground) of the posterior");
    v("background_uniform", background_uniform,
      "share of the background colour model spread evenly over all colours (colours no "
      "training image showed count as background)");
    v("crf", crf, "smooth the thresholded mask by a pairwise CRF solved exactly by graph cut");
    v("pairwise_weight", pairwise_weight, "w_V: weight of the Potts term against the unary");
    v("contrast_sigma", contrast_sigma, "s: the Lab colour-difference scale of the Potts term");
    v("pairwise_form", pairwise_form,
      "contrast: w exp(-d^2/2s^2) (cuts follow colour edges); squared_difference: w (d/s)^2 as "
      "printed in the paper",
      {{"contrast", PairwiseForm::kContrast},
       {"squared_difference", PairwiseForm::kSquaredDifference}});
    v("crf_margin_px", crf_margin_px,
      "the CRF graph covers the thresholded foreground's bounding box grown by this, pixels");
    v("min_pixels", min_pixels, "foreground components with fewer pixels are dropped");
  }
  void Check() const;
};

// CIE L*a*b* (D65) of an 8-bit sRGB colour.
Eigen::Vector3f RgbToLab(const Rgb8& rgb);

// Foreground and background colour histograms of one class in Lab.
class ColourModel {
 public:
  explicit ColourModel(const ColourSegmentationOptions& options);

  // Adds the pixels of an 8-bit RGB image (width * height * 3): mask != 0 to the foreground,
  // the others to the background where `background_mask` (if not empty) is non-zero.
  void Add(const std::vector<uint8_t>& rgb, const std::vector<uint8_t>& mask,
           const std::vector<uint8_t>& background_mask = {});
  void AddForeground(const Rgb8& colour, double weight = 1);
  void AddBackground(const Rgb8& colour, double weight = 1);
  // Adds `other`'s foreground counts to this model's foreground (as_foreground) or background
  // (the background of one class is the others' foreground). Same bins required.
  void Merge(const ColourModel& other, bool as_foreground);

  // P(foreground | colour) by Bayes over the two normalised histograms; the background's has a
  // uniform share (background_uniform), so a colour never seen is background.
  float Posterior(const Rgb8& colour) const;
  double foreground_count() const { return foreground_total_; }
  double background_count() const { return background_total_; }
  const ColourSegmentationOptions& options() const { return options_; }

 private:
  size_t Bin(const Rgb8& colour) const;
  ColourSegmentationOptions options_;
  std::vector<double> foreground_, background_;
  double foreground_total_ = 0, background_total_ = 0;
};

struct ColourSegmentation {
  std::vector<uint8_t> mask;  // width * height, 255 = foreground
  // Connected foreground components (4-neighbours, >= min_pixels), largest first: per pixel
  // its component index + 1 in `labels` (0 = none), and each component's size.
  std::vector<int32_t> labels;
  std::vector<size_t> component_pixels;
  size_t thresholded_pixels = 0;  // foreground before the CRF
};

// Segments an 8-bit RGB image of width x height. Pixels where `valid` (if not empty) is zero
// (no depth) are background. Deterministic and thread-safe.
ColourSegmentation SegmentByColour(const std::vector<uint8_t>& rgb, int width, int height,
                                   const ColourModel& model,
                                   const std::vector<uint8_t>& valid = {});

}  // namespace evalrun
