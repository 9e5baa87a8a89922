#pragma once

// Colour co-occurrence histograms (CCH; Ekvall, Hoffmann, Kragic, "Object recognition and pose
// estimation for robotic manipulation using color cooccurrence histograms", IROS 2003, sec. II
// and III, after Chang & Krumm, CVPR 1999): an image descriptor of `Observation::view`.
//
// Pipeline (the paper's order): colour normalisation of the image (sec. III, "to reduce the
// effect of varying illumination"), quantisation to a per-object palette found by k-means in
// colour space (sec. III: all images of one object share the cluster centres), then counts of
// pixel pairs by their two quantised colours, normalised by the number of pairs, compared by
// histogram intersection mu = sum_n min(h1[n], h2[n]) (eq. 1).
//
// Pairs are unordered and a pixel is never paired with itself: {p, q}, p != q, counts once in
// bin (min(c_p, c_q), max(c_p, c_q)), so a block holds the L (L + 1) / 2 bins of the upper
// triangle a <= b, row by row (index a L - a (a - 1) / 2 + b - a), over L = K palette colours
// plus, with max_colour_distance > 0, the "other" colour L - 1. Counting ordered pairs
// instead would double every off-diagonal bin of both histograms alike and give the same
// intersection with twice the bins.
//   training views, train_pairs "all" (the paper, sec. III: "a full sample including all
//     object pixel pairs"): every pair of object (mask) pixels, counted from the colour counts
//     n_a as n_a n_b (a < b) and n_a (n_a - 1) / 2, O(pixels + K^2); train_pairs "d_max" (the
//     default, see CchOptions): the query's rule below;
//   queries: pairs separated by less than d_max pixels in x and in y (|dx| < d_max and
//     |dy| < d_max; sec. III's "less than 10 pixels in X and Y").
// With distance_bins > 1 a block is split by the pair's distance max(|dx|, |dy|) in
// [1, d_max) (the paper's distance CCH, sec. II); training then uses the d_max rule too, since
// "all pairs" has no common distance range with a query.
//
// One palette per object, one database: a signature is the concatenation of one block per
// fitted object, block o being the CCH quantised with object o's palette. A training view of
// object o fills block o only (zeros elsewhere); a query fills every block, each normalised to
// sum 1 on its own. The intersection of a query with a training entry of object o is then
// exactly the paper's block-o intersection (the zero blocks add min(x, 0) = 0), and one
// nearest-neighbour search over all entries compares every object with its own palette.
// Which observations are training views: those with `Observation::training_object` set (the
// runner sets it on training views), which must name one of the fitted palettes' objects;
// an observation without it is a query.

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "descriptors/descriptor.h"
#include "descriptors/image_search.h"
#include "histogram/distance.h"

namespace evalrun {

// How colours are normalised before quantisation (the paper does not say which method).
enum class CchNormalisation {
  kNone,
  // Grey world, von Kries form: each channel times 128 / mean(channel) over the normalised
  // region, so per-channel gains (a coloured or dimmer illuminant) cancel exactly up to
  // clipping -- and so does the region's own overall colour cast.
  kGreyWorld,
  // Normalised rgb: 255 (R, G, B) / (R + G + B); removes intensity (shading) per pixel, but
  // black, grey and white become one colour. Pixels with R + G + B < 24 (chromaticity is
  // noise there) map to grey (85, 85, 85).
  kRgbChromaticity,
};

// One object's colour palette: k-means centres in the normalised colour space (0..255).
struct CchPalette {
  std::string object;
  std::vector<Eigen::Vector3d> colours;

  template <class V>
  void VisitFields(V& v) {
    v("object", object, "object id the palette belongs to");
    v("colours", colours, "cluster centres [r, g, b] in the normalised colour space, 0..255");
  }
  void Check() const;
};

// Colour handling shared by CCH and the X-Y histogram baseline (xy_histogram.h).
struct CchColourOptions {
  // None by default: the harness renders training and test views under the same lighting
  // unless a perturbation changes it, and every normalisation loses something there. Grey
  // world over an object-only training image also removes the object's own colour cast and is
  // taken over a different region (the object) than in a cluttered scene (the whole image);
  // chromaticity merges black, grey and white print. Use them for illumination sweeps.
  CchNormalisation normalisation = CchNormalisation::kNone;
  // The paper's 50 (sec. IV-B, cross-validated for the rice packet); on the YCB measurement
  // of CchOptions::train_pairs, 8 / 16 / 32 / 50 colours recognised 1.000 each with d_max
  // training pairs (0.847 / 0.958 / 1.000 / 1.000 with all pairs), and 50 estimated yaw best.
  int colors = 50;
  // A pixel farther than this (RGB distance in the normalised space) from every palette colour
  // is "other", one more colour: clutter of colours the object does not have then matches no
  // bin of the object's histogram instead of being forced onto its nearest object colour. 0:
  // every pixel takes its nearest colour (the paper's literal scheme).
  double max_colour_distance = 40;
  uint64_t seed = 1;
  int kmeans_samples = 20000;
  int kmeans_iterations = 50;
  // Learned by Fit (one per object, in the order the objects first appear); empty before.
  std::vector<CchPalette> palettes;

  // Colours a histogram distinguishes: the palette plus "other" when max_colour_distance > 0.
  int labels() const { return colors + (max_colour_distance > 0 ? 1 : 0); }

  template <class V>
  void VisitFields(V& v) {
    v("normalisation", normalisation,
      "colour normalisation before quantisation: none, grey_world (each channel to mean 128 "
      "over the described pixels; cancels illuminant gains) or rgb_chromaticity "
      "(255 (R,G,B)/(R+G+B); drops intensity)",
      {{"none", CchNormalisation::kNone},
       {"grey_world", CchNormalisation::kGreyWorld},
       {"rgb_chromaticity", CchNormalisation::kRgbChromaticity}});
    v("colors", colors, "palette size K per object (the paper's 50)");
    v("max_colour_distance", max_colour_distance,
      "pixels farther than this from every palette colour count as one extra colour, "
      "\"other\" (RGB units after normalisation); 0 = always the nearest palette colour");
    v("seed", seed, "seed of the k-means++ initialisation (per object: hashed with its id)");
    v("kmeans_samples", kmeans_samples,
      "at most this many training pixels per object feed k-means (an even stride over them)");
    v("kmeans_iterations", kmeans_iterations, "Lloyd iterations at most");
    v("palettes", palettes, "per-object palettes, learned by Fit from the training views");
  }
  void Check() const;
};

// Which pairs a training view counts.
enum class CchTrainPairs {
  kAll,   // every pair of object pixels (the paper, sec. III)
  kDMax,  // the query's rule: pairs closer than d_max in x and y
};

struct CchOptions {
  CchColourOptions colour;
  int d_max = 10;  // pixels; the paper's 10
  int distance_bins = 1;
  // The paper's all-pairs training histogram is a function of the colour counts alone
  // (n_a n_b), while a query counts local pairs, so even a training image matches its own query
  // histogram well below 1 (0.7 on cch_test's textured square). Measured on the six YCB objects
  // (36 training yaws at 20 deg elevation, 36 test yaws between them at 28 deg and 0.7 m
  // instead of 0.6 m; K = 50): recognition 1.000 either way at K = 50 (0.958 "all" against
  // 1.000 "d_max" at K = 16), banana + scissors yaw error 28 deg against 40 deg (56 / 47 of
  // 72 within 30 deg, sigma 10). Hence d_max; "all" reproduces the paper.
  CchTrainPairs train_pairs = CchTrainPairs::kDMax;

  template <class V>
  void VisitFields(V& v) {
    colour.VisitFields(v);
    v("train_pairs", train_pairs,
      "pairs a training view counts: all (every object pixel pair, the paper) or d_max (the "
      "query's rule); distance_bins > 1 implies d_max",
      {{"all", CchTrainPairs::kAll}, {"d_max", CchTrainPairs::kDMax}});
    v("d_max", d_max,
      "query pairs are closer than this many pixels in x and in y (the paper's 10)");
    v("distance_bins", distance_bins,
      "1 = pure colour CCH (the paper's choice for pose); more splits each block by the pair "
      "distance max(|dx|,|dy|) in [1, d_max), and training then uses d_max pairs too");
  }
  void Check() const;
};

std::unique_ptr<Descriptor> CreateCch(const CchOptions& options = {});

// A pixel rectangle [x_begin, x_end) x [y_begin, y_end).
struct PixelRect {
  int x_begin = 0, x_end = 0, y_begin = 0, y_end = 0;

  int width() const { return x_end - x_begin; }
  int height() const { return y_end - y_begin; }
  int64_t area() const {
    return empty() ? 0 : static_cast<int64_t>(width()) * static_cast<int64_t>(height());
  }
  bool empty() const { return x_end <= x_begin || y_end <= y_begin; }
  bool operator==(const PixelRect& o) const {
    return x_begin == o.x_begin && x_end == o.x_end && y_begin == o.y_begin && y_end == o.y_end;
  }
};

// An 8-bit RGB image, row-major, width * height * 3 (RenderedView::rgb's layout).
struct RgbImageView {
  const uint8_t* rgb = nullptr;
  int width = 0;
  int height = 0;
};
inline RgbImageView ImageOf(const RenderedView& view) {
  return {view.rgb.data(), view.width(), view.height()};
}

// `image` normalised by `method`; grey world's channel means are taken over the pixels where
// `region` (width * height, nonzero = in) is set, or over the whole image when it is null.
std::vector<uint8_t> NormaliseColours(const RgbImageView& image, const uint8_t* region,
                                      CchNormalisation method);
// The same for a list of colours (a cloud's point colours: Fit on cloud-only observations).
std::vector<Eigen::Vector3d> NormaliseColourList(const std::vector<std::array<uint8_t, 3>>& rgb,
                                                 CchNormalisation method);

// k-means (Lloyd) with k-means++ seeding from `seed` (util/random.h's Rng, own uniform draws,
// so the palette is bit-identical on every thread count and standard library). Not
// cv::kmeans: its seeding draws from cv::theRNG(), a per-thread generator that Fit would have
// to reseed (a side effect on whatever else runs on that thread), and its result depends on
// the OpenCV version; this keeps OpenCV out of the descriptors library too. Fewer distinct
// colours than k give repeated centres (never the nearest, so their bins stay empty). Throws
// DescriptorError on no colours.
std::vector<Eigen::Vector3d> KMeansPalette(const std::vector<Eigen::Vector3d>& colours, int k,
                                           uint64_t seed, int iterations);

// The fitted palettes, quantisation and the histograms, for the runner's window search and yaw
// estimation (CchModelOf gives the one inside a fitted "cch" descriptor).
class CchModel {
 public:
  explicit CchModel(const CchOptions& options);  // throws OptionError when !Check()

  const CchOptions& options() const { return options_; }
  size_t objects() const { return options_.colour.palettes.size(); }
  const std::string& object_id(size_t object) const {
    return options_.colour.palettes[object].object;
  }
  std::optional<size_t> ObjectIndex(std::string_view object_id) const;
  int colors() const { return options_.colour.colors; }
  // Colours of a histogram: the palette's and "other" (index colors()) when enabled.
  int labels() const { return options_.colour.labels(); }
  // Bins of one object's block, and of a whole signature (objects() blocks).
  size_t block_size() const;
  size_t dimension() const { return block_size() * objects(); }

  // Per pixel of the (already normalised) image the index of the nearest colour of `object`'s
  // palette, or colors() ("other") past max_colour_distance (looked up in a 32^3 table of
  // 5-bit cell centres: at most 4 levels per channel from exact, far below the palettes'
  // spacing).
  std::vector<uint8_t> Quantise(const RgbImageView& normalised, size_t object) const;
  uint8_t QuantiseColour(const uint8_t* rgb, size_t object) const;

  // Block of `object` (sum 1) over the pixels of `labels` (width * height palette indices,
  // kExcluded = not described): all pairs or the d_max pairs, as the class comment says.
  static constexpr uint8_t kExcluded = 255;
  std::vector<float> Block(const std::vector<uint8_t>& labels, int width, int height,
                           bool all_pairs) const;

  // A training view of `object`: its mask pixels, normalised over the mask, all pairs, in
  // block `object` of a full signature. Throws DescriptorError when the mask has < 2 pixels.
  std::vector<float> TrainingSignature(const RenderedView& view, size_t object) const;
  // A query over the mask pixels (normalised over the mask): d_max pairs, every block.
  std::vector<float> MaskQuerySignature(const RenderedView& view) const;
  // A query over every pixel of `window` (the image normalised as a whole first, as the paper
  // normalises the image before searching it): d_max pairs, every block.
  std::vector<float> WindowQuerySignature(const RgbImageView& image, const PixelRect& window) const;
  // The same for one object's block only (what the yaw vote compares).
  std::vector<float> WindowQueryBlock(const RgbImageView& image, const PixelRect& window,
                                      size_t object) const;

  // Block `object` of a full signature (or `signature` itself when it is one block long).
  std::vector<float> BlockOf(const std::vector<float>& signature, size_t object) const;

 private:
  CchOptions options_;
  std::vector<std::vector<uint8_t>> tables_;  // per object: 32^3 cell -> palette index
};

// The model of a "cch" descriptor, null for any other descriptor.
const CchModel* CchModelOf(const Descriptor& descriptor);

namespace cch_internal {

// The palettes Fit learns: per object (Observation::training_object, in first-appearance
// order), the normalised colours of its training observations' mask pixels (or point colours
// when the observation has no view), an even stride of at most `kmeans_samples`, clustered by
// KMeansPalette with a seed hashed from (seed, "cch", object). Observations without
// training_object are skipped; throws DescriptorError when that leaves none.
std::vector<CchPalette> FitPalettes(const CchColourOptions& options,
                                    const std::vector<const Observation*>& training);

// The 32^3 lookup table of one palette; cells farther than max_distance (> 0) from every
// colour map to colours.size() ("other").
std::vector<uint8_t> PaletteTable(const std::vector<Eigen::Vector3d>& colours, double max_distance);

// Index of the unordered colour pair {a, b} in a block's upper triangle of k colours (the
// header comment's a k - a (a - 1) / 2 + b - a, a <= b).
inline size_t PairIndex(int a, int b, int k) {
  if (a > b) std::swap(a, b);
  return static_cast<size_t>(a * k - a * (a - 1) / 2 + (b - a));
}

// CchModel and XyHistogramModel differ only in how they count one block from the palette
// indices of a crop (width * height, CchModel::kExcluded = not described): a BlockCounter. The
// functions below, shared by both, cut the crops (a view's mask pixels normalised over the
// mask, a window of the image normalised as a whole) and lay the blocks out in a signature
// (one block per fitted object).
using BlockCounter =
    std::function<std::vector<float>(const std::vector<uint8_t>& labels, int width, int height)>;
// A training view of `object`: its mask pixels in block `object`, zeros elsewhere. Throws
// DescriptorError on a view without rgb or mask of its size, or an empty mask.
std::vector<float> TrainingSignature(const CchModel& palettes, const RenderedView& view,
                                     size_t object, const BlockCounter& count);
// A query over the mask pixels: every object's block.
std::vector<float> MaskQuerySignature(const CchModel& palettes, const RenderedView& view,
                                      const BlockCounter& count);
// A query over every pixel of `window` (clipped to the image): every object's block, or only
// `object`'s when set. Throws DescriptorError when the window misses the image.
std::vector<float> WindowQuerySignature(const CchModel& palettes, const RgbImageView& image,
                                        const PixelRect& window, std::optional<size_t> object,
                                        const BlockCounter& count);
// Block `object` of a signature of `objects` blocks of `block_size` bins, or `signature` itself
// when it is one block long; `expected` names the signature in the size check's message.
std::vector<float> BlockOf(const std::vector<float>& signature, size_t object, size_t block_size,
                           size_t objects, const char* expected);
// The palette indices of `object` for every pixel of `image` normalised as a whole (what the
// window searches count from).
std::vector<uint8_t> ImageLabels(const CchModel& palettes, const RgbImageView& image,
                                 size_t object);

// The d_max pairs of `labels` (width * height palette indices) by running box counts: calls
// visit(x, y, a, box) for every pixel p = (x, y) in [0, cols) x [0, rows) whose label a is
// not CchModel::kExcluded, `box` holding the k colour counts of the described pixels q with
// |x_q - x| < d_max and |y_q - y| < d_max (anywhere in the image), p itself included: the
// visitor subtracts it (taking p out of the box here and back in after cost ~15 % in
// SearchCch, the box's next vectorised update waiting on that store). The box slides by one
// column at a time, O(pixels K) instead of O(pixels d_max^2). CchModel::Block sums the boxes
// of a whole crop, SearchCch those of each stride x stride cell.
template <class Visit>
void VisitPairBoxes(const std::vector<uint8_t>& labels, int width, int height, int k, int d_max,
                    int rows, int cols, Visit&& visit) {
  const int r = d_max - 1;
  std::vector<int32_t> column(static_cast<size_t>(width) * k, 0);  // per x: the rows' counts
  std::vector<int32_t> box(static_cast<size_t>(k));
  const auto add_row = [&](int y, int32_t delta) {
    if (y < 0 || y >= height) return;
    const uint8_t* row = labels.data() + static_cast<size_t>(y) * width;
    for (int x = 0; x < width; ++x)
      if (row[x] != CchModel::kExcluded) column[static_cast<size_t>(x) * k + row[x]] += delta;
  };
  for (int y = 0; y <= r; ++y) add_row(y, 1);
  for (int y = 0; y < rows; ++y) {
    if (y > 0) {
      add_row(y + r, 1);
      add_row(y - 1 - r, -1);
    }
    std::fill(box.begin(), box.end(), 0);
    for (int x = 0; x <= r && x < width; ++x) {
      const int32_t* c = column.data() + static_cast<size_t>(x) * k;
      for (int j = 0; j < k; ++j) box[j] += c[j];
    }
    const uint8_t* row = labels.data() + static_cast<size_t>(y) * width;
    for (int x = 0; x < cols; ++x) {
      if (x > 0) {
        if (x + r < width) {
          const int32_t* c = column.data() + static_cast<size_t>(x + r) * k;
          for (int j = 0; j < k; ++j) box[j] += c[j];
        }
        if (x - 1 - r >= 0) {
          const int32_t* c = column.data() + static_cast<size_t>(x - 1 - r) * k;
          for (int j = 0; j < k; ++j) box[j] -= c[j];
        }
      }
      const uint8_t a = row[x];
      if (a == CchModel::kExcluded) continue;
      visit(x, y, a, static_cast<const int32_t*>(box.data()));
    }
  }
}

// What both descriptors' Compute does: throws DescriptorError "<descriptor>: <id>: ..." on an
// observation without a view (`no_image` says why that is not enough), an unfitted model, or
// a training view of an object without a palette; otherwise the one histogram
// describe(view, object), object being the training object's palette index or nullopt for a
// query.
Signature DescribeObservation(
    std::string_view descriptor, std::string_view no_image, const CchModel& palettes,
    const Observation& observation,
    const std::function<std::vector<float>(const RenderedView&, std::optional<size_t>)>& describe);

// The "cch" and "xy_histogram" descriptors: a palette model (CchModel, XyHistogramModel) that
// Fit gives its palettes, compared by histogram intersection (eq. 1). `type` and `no_image`
// must outlive the descriptor (string literals).
template <class Model>
class PaletteDescriptor : public Descriptor, public ImageSearch {
 public:
  using Options = std::decay_t<decltype(std::declval<const Model&>().options())>;

  PaletteDescriptor(const Options& options, std::string_view type, std::string_view no_image)
      : model_(options), type_(type), no_image_(no_image) {}
  std::string_view name() const override { return type_; }
  bool uses_color() const override { return true; }
  size_t dimension() const override { return model_.dimension(); }
  DistanceType default_distance() const override { return DistanceType::kIntersection; }
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(model_.options());
    json["type"] = std::string(type_);
    return json;
  }
  bool learns_from_training() const override { return model_.objects() == 0; }
  std::shared_ptr<const Descriptor> Fit(
      const std::vector<const Observation*>& training) const override {
    Options fitted = model_.options();
    fitted.colour.palettes = FitPalettes(fitted.colour, training);
    return std::make_shared<PaletteDescriptor>(fitted, type_, no_image_);
  }
  Signature Compute(const Observation& observation) const override {
    return DescribeObservation(type_, no_image_, palettes(), observation,
                               [this](const RenderedView& view, std::optional<size_t> object) {
                                 return object ? model_.TrainingSignature(view, *object)
                                               : model_.MaskQuerySignature(view);
                               });
  }
  const Model& model() const { return model_; }

  const ImageSearch* image_search() const override { return this; }
  std::optional<size_t> ObjectIndex(std::string_view object_id) const override {
    return palettes().ObjectIndex(object_id);
  }
  // Defined per model: SearchCch (cch_search.cc), SearchXyHistogram (xy_histogram.cc).
  CchSearchResult Search(size_t object, const RgbImageView& image,
                         const std::vector<std::vector<float>>& references,
                         const CchSearchOptions& options) const override;
  std::vector<float> WindowSignature(const RgbImageView& image, const PixelRect& window,
                                     size_t object) const override {
    const std::vector<float> block = model_.WindowQueryBlock(image, window, object);
    std::vector<float> signature(model_.block_size() * model_.objects(), 0.f);
    std::copy(block.begin(), block.end(),
              signature.begin() + static_cast<std::ptrdiff_t>(object * model_.block_size()));
    return signature;
  }
  std::vector<float> MaskQuerySignature(const RenderedView& view) const override {
    return model_.MaskQuerySignature(view);
  }

 private:
  const CchModel& palettes() const {
    if constexpr (std::is_same_v<Model, CchModel>)
      return model_;
    else
      return model_.palettes();
  }

  Model model_;
  std::string_view type_, no_image_;
};

template <>
CchSearchResult PaletteDescriptor<CchModel>::Search(
    size_t object, const RgbImageView& image, const std::vector<std::vector<float>>& references,
    const CchSearchOptions& options) const;

// The model inside a PaletteDescriptor<Model> of registry type `type`, null for any other
// descriptor (the registry makes every descriptor of that type a PaletteDescriptor<Model>).
template <class Model>
const Model* ModelOf(const Descriptor& descriptor, std::string_view type) {
  if (descriptor.name() != type) return nullptr;
  return &static_cast<const PaletteDescriptor<Model>&>(descriptor).model();
}

}  // namespace cch_internal

}  // namespace evalrun
