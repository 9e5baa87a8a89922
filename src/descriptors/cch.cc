#include "descriptors/cch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "config/fields.h"
#include "descriptors/descriptor_common.h"
#include "util/random.h"

namespace evalrun {

void CchPalette::Check() const {
  CheckNotEmpty("object", object);
  for (const Eigen::Vector3d& c : colours) {
    if (!(c.array() >= 0).all() || !(c.array() <= 255).all())
      throw OptionError("colours", "expected [r, g, b] in 0..255");
  }
}

void CchColourOptions::Check() const {
  // Palette indices are bytes, "other" takes one more and 255 marks excluded pixels.
  CheckRange("colors", colors, 2, 253);
  CheckRange("max_colour_distance", max_colour_distance, 0, 1000);
  CheckRange("kmeans_samples", kmeans_samples, 100, 1e8);
  CheckRange("kmeans_iterations", kmeans_iterations, 1, 10000);
  for (size_t i = 0; i < palettes.size(); ++i) {
    try {
      palettes[i].Check();
    } catch (const OptionError& e) {
      throw OptionError("palettes[" + std::to_string(i) + "]." + e.key(), e.what());
    }
    if (palettes[i].colours.size() != static_cast<size_t>(colors))
      throw OptionError("palettes", "expected " + std::to_string(colors) +
                                        " colours per palette, found " +
                                        std::to_string(palettes[i].colours.size()) + " for " +
                                        palettes[i].object);
    for (size_t j = 0; j < i; ++j) {
      if (palettes[j].object == palettes[i].object)
        throw OptionError("palettes",
                          "expected one palette per object, found two for " + palettes[i].object);
    }
  }
}

void CchOptions::Check() const {
  colour.Check();
  CheckRange("d_max", d_max, 2, 100);
  CheckRange("distance_bins", distance_bins, 1, 99);
  if (distance_bins > d_max - 1)
    throw OptionError("distance_bins", "expected at most d_max - 1 = " + std::to_string(d_max - 1) +
                                           " bins, found " + std::to_string(distance_bins));
}

namespace {

constexpr int kDarkSum = 24;  // R + G + B below it: chromaticity is noise (see CchNormalisation)

// A per-pixel colour map: the grey-world gains of one region, or chromaticity, or identity.
struct ColourMap {
  CchNormalisation method = CchNormalisation::kNone;
  double gain[3] = {1, 1, 1};

  void Apply(const uint8_t* in, uint8_t* out) const {
    switch (method) {
      case CchNormalisation::kNone:
        out[0] = in[0], out[1] = in[1], out[2] = in[2];
        return;
      case CchNormalisation::kGreyWorld:
        for (int c = 0; c < 3; ++c)
          out[c] = static_cast<uint8_t>(std::min(255.0, std::floor(in[c] * gain[c] + 0.5)));
        return;
      case CchNormalisation::kRgbChromaticity: {
        const int sum = in[0] + in[1] + in[2];
        if (sum < kDarkSum) {
          out[0] = out[1] = out[2] = 85;
          return;
        }
        for (int c = 0; c < 3; ++c) out[c] = static_cast<uint8_t>((510 * in[c] + sum) / (2 * sum));
        return;
      }
    }
  }
  Eigen::Vector3d ApplyDouble(const uint8_t* in) const {
    uint8_t out[3] = {0, 0, 0};
    Apply(in, out);
    return Eigen::Vector3d(out[0], out[1], out[2]);
  }
};

// Gains 128 / mean(channel) from the channel sums over `count` pixels; a channel that is 0
// everywhere keeps gain 1.
ColourMap MakeColourMap(CchNormalisation method, const double sums[3], double count) {
  ColourMap map;
  map.method = method;
  if (method != CchNormalisation::kGreyWorld) return map;
  for (int c = 0; c < 3; ++c) map.gain[c] = sums[c] > 0 ? 128.0 * count / sums[c] : 1.0;
  return map;
}

ColourMap ImageColourMap(const RgbImageView& image, const uint8_t* region,
                         CchNormalisation method) {
  double sums[3] = {0, 0, 0}, count = 0;
  if (method == CchNormalisation::kGreyWorld) {
    const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
    // Sums of 8-bit values in double: exact up to 2^53 / 255 pixels.
    for (size_t i = 0; i < n; ++i) {
      if (region != nullptr && region[i] == 0) continue;
      for (int c = 0; c < 3; ++c) sums[c] += image.rgb[3 * i + c];
      count += 1;
    }
  }
  return MakeColourMap(method, sums, count);
}

using cch_internal::PairIndex;

uint64_t Uniform53(Rng& rng) { return rng() >> 11; }
double Uniform01(Rng& rng) { return static_cast<double>(Uniform53(rng)) * 0x1.0p-53; }

// Smallest rectangle holding every mask pixel; empty when none.
PixelRect MaskBounds(const RenderedView& view) {
  PixelRect r{view.width(), 0, view.height(), 0};
  for (int y = 0; y < view.height(); ++y) {
    const uint8_t* row = view.mask.data() + static_cast<size_t>(y) * view.width();
    for (int x = 0; x < view.width(); ++x) {
      if (row[x] == 0) continue;
      r.x_begin = std::min(r.x_begin, x);
      r.x_end = std::max(r.x_end, x + 1);
      r.y_begin = std::min(r.y_begin, y);
      r.y_end = std::max(r.y_end, y + 1);
    }
  }
  return r.empty() ? PixelRect{} : r;
}

void RequireView(const RenderedView& view) {
  const size_t n = static_cast<size_t>(view.width()) * static_cast<size_t>(view.height());
  if (view.width() <= 0 || view.height() <= 0 || view.rgb.size() != 3 * n)
    throw DescriptorError("the view has no rgb image of its width x height");
  if (view.mask.size() != n) throw DescriptorError("the view has no mask of its width x height");
}

// Normalised colours of the pixels of `rect` where `mask` (full-image, may be null) is set;
// excluded pixels get colour 0 and a cleared flag in *in.
void CropNormalised(const RgbImageView& image, const uint8_t* mask, const PixelRect& rect,
                    const ColourMap& map, std::vector<uint8_t>* rgb, std::vector<uint8_t>* in) {
  rgb->assign(static_cast<size_t>(rect.area()) * 3, 0);
  in->assign(static_cast<size_t>(rect.area()), 0);
  size_t i = 0;
  for (int y = rect.y_begin; y < rect.y_end; ++y) {
    for (int x = rect.x_begin; x < rect.x_end; ++x, ++i) {
      const size_t p = static_cast<size_t>(y) * image.width + x;
      if (mask != nullptr && mask[p] == 0) continue;
      map.Apply(image.rgb + 3 * p, rgb->data() + 3 * i);
      (*in)[i] = 1;
    }
  }
}

}  // namespace

std::vector<uint8_t> NormaliseColours(const RgbImageView& image, const uint8_t* region,
                                      CchNormalisation method) {
  const ColourMap map = ImageColourMap(image, region, method);
  const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  std::vector<uint8_t> out(3 * n);
  for (size_t i = 0; i < n; ++i) map.Apply(image.rgb + 3 * i, out.data() + 3 * i);
  return out;
}

std::vector<Eigen::Vector3d> NormaliseColourList(const std::vector<std::array<uint8_t, 3>>& rgb,
                                                 CchNormalisation method) {
  double sums[3] = {0, 0, 0};
  for (const auto& c : rgb)
    for (int k = 0; k < 3; ++k) sums[k] += c[k];
  const ColourMap map = MakeColourMap(method, sums, static_cast<double>(rgb.size()));
  std::vector<Eigen::Vector3d> out;
  out.reserve(rgb.size());
  for (const auto& c : rgb) out.push_back(map.ApplyDouble(c.data()));
  return out;
}

std::vector<Eigen::Vector3d> KMeansPalette(const std::vector<Eigen::Vector3d>& colours, int k,
                                           uint64_t seed, int iterations) {
  const size_t n = colours.size();
  if (n == 0) throw DescriptorError("k-means: no colours to cluster");
  if (k < 1) throw std::invalid_argument("KMeansPalette: k >= 1");
  Rng rng(seed);
  const auto pick = [&](double u) { return std::min(static_cast<size_t>(u * n), n - 1); };
  // k-means++ (Arthur & Vassilvitskii 2007): each next centre drawn with probability
  // proportional to the squared distance to the nearest centre so far.
  std::vector<Eigen::Vector3d> centres;
  centres.reserve(static_cast<size_t>(k));
  centres.push_back(colours[pick(Uniform01(rng))]);
  std::vector<double> d2(n);
  for (size_t i = 0; i < n; ++i) d2[i] = (colours[i] - centres[0]).squaredNorm();
  while (static_cast<int>(centres.size()) < k) {
    double total = 0;
    for (double d : d2) total += d;
    size_t chosen = 0;
    if (total <= 0) {
      chosen = pick(Uniform01(rng));  // every colour is a centre already: repeat one
    } else {
      const double target = Uniform01(rng) * total;
      double cumulative = 0;
      chosen = n - 1;
      for (size_t i = 0; i < n; ++i) {
        cumulative += d2[i];
        if (cumulative > target && d2[i] > 0) {
          chosen = i;
          break;
        }
      }
    }
    centres.push_back(colours[chosen]);
    for (size_t i = 0; i < n; ++i)
      d2[i] = std::min(d2[i], (colours[i] - centres.back()).squaredNorm());
  }
  // Lloyd: nearest centre (the first of equals), then means; an empty cluster keeps its centre.
  std::vector<int> assignment(n, -1);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (size_t i = 0; i < n; ++i) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double d = (colours[i] - centres[static_cast<size_t>(c)]).squaredNorm();
        if (d < best_d) best_d = d, best = c;
      }
      if (assignment[i] != best) assignment[i] = best, changed = true;
    }
    if (!changed) break;
    std::vector<Eigen::Vector3d> sums(static_cast<size_t>(k), Eigen::Vector3d::Zero());
    std::vector<size_t> counts(static_cast<size_t>(k), 0);
    for (size_t i = 0; i < n; ++i) {
      sums[static_cast<size_t>(assignment[i])] += colours[i];
      ++counts[static_cast<size_t>(assignment[i])];
    }
    for (size_t c = 0; c < static_cast<size_t>(k); ++c)
      if (counts[c] > 0) centres[c] = sums[c] / static_cast<double>(counts[c]);
  }
  return centres;
}

namespace cch_internal {

std::vector<uint8_t> PaletteTable(const std::vector<Eigen::Vector3d>& colours,
                                  double max_distance) {
  const double max_d2 =
      max_distance > 0 ? max_distance * max_distance : std::numeric_limits<double>::infinity();
  std::vector<uint8_t> table(32 * 32 * 32);
  for (int r = 0; r < 32; ++r) {
    for (int g = 0; g < 32; ++g) {
      for (int b = 0; b < 32; ++b) {
        const Eigen::Vector3d centre(8 * r + 3.5, 8 * g + 3.5, 8 * b + 3.5);
        int best = 0;
        double best_d = std::numeric_limits<double>::infinity();
        for (size_t c = 0; c < colours.size(); ++c) {
          const double d = (centre - colours[c]).squaredNorm();
          if (d < best_d) best_d = d, best = static_cast<int>(c);
        }
        if (best_d > max_d2) best = static_cast<int>(colours.size());  // "other"
        table[static_cast<size_t>((r << 10) | (g << 5) | b)] = static_cast<uint8_t>(best);
      }
    }
  }
  return table;
}

std::vector<CchPalette> FitPalettes(const CchColourOptions& options,
                                    const std::vector<const Observation*>& training) {
  // Objects in first-appearance order, each with its observations.
  std::vector<std::string> objects;
  std::vector<std::vector<const Observation*>> members;
  for (const Observation* observation : training) {
    if (observation == nullptr || observation->training_object.empty()) continue;
    const std::string& object = observation->training_object;
    const auto it = std::find(objects.begin(), objects.end(), object);
    if (it == objects.end()) {
      objects.push_back(object);
      members.emplace_back();
    }
    members[static_cast<size_t>(std::find(objects.begin(), objects.end(), object) -
                                objects.begin())]
        .push_back(observation);
  }
  if (objects.empty())
    throw DescriptorError(
        "cch: Fit found no training observation (one with training_object set) to learn "
        "palettes from");
  std::vector<CchPalette> palettes;
  for (size_t o = 0; o < objects.size(); ++o) {
    // Pass 1: how many colours the object has, for an even stride over all of them.
    size_t total = 0;
    for (const Observation* observation : members[o]) {
      if (observation->view != nullptr)
        total += static_cast<size_t>(std::count_if(observation->view->mask.begin(),
                                                   observation->view->mask.end(),
                                                   [](uint8_t m) { return m != 0; }));
      else
        total += observation->points.rgb.size();
    }
    const size_t stride =
        std::max<size_t>(1, (total + static_cast<size_t>(options.kmeans_samples) - 1) /
                                static_cast<size_t>(options.kmeans_samples));
    std::vector<Eigen::Vector3d> samples;
    size_t counter = 0;
    for (const Observation* observation : members[o]) {
      if (observation->view != nullptr) {
        const RenderedView& view = *observation->view;
        RequireView(view);
        const RgbImageView image = ImageOf(view);
        const ColourMap map = ImageColourMap(image, view.mask.data(), options.normalisation);
        for (size_t p = 0; p < view.mask.size(); ++p) {
          if (view.mask[p] == 0) continue;
          if (counter++ % stride == 0) samples.push_back(map.ApplyDouble(image.rgb + 3 * p));
        }
      } else {
        const std::vector<Eigen::Vector3d> colours =
            NormaliseColourList(observation->points.rgb, options.normalisation);
        for (const Eigen::Vector3d& c : colours)
          if (counter++ % stride == 0) samples.push_back(c);
      }
    }
    if (samples.empty())
      throw DescriptorError("cch: Fit: the training views of " + objects[o] +
                            " have no object pixels or point colours");
    CchPalette palette;
    palette.object = objects[o];
    palette.colours = KMeansPalette(samples, options.colors,
                                    DeriveSeed(options.seed, {"cch", "palette", objects[o]}),
                                    options.kmeans_iterations);
    palettes.push_back(std::move(palette));
  }
  return palettes;
}

}  // namespace cch_internal

namespace {

// Normalised colours of a rectangle of an image and which of its pixels are described.
struct Crop {
  PixelRect rect;
  std::vector<uint8_t> rgb;  // rect.area() * 3, normalised
  std::vector<uint8_t> in;   // rect.area(), 1 = described
};

// The mask pixels of `view` in the mask's bounding box, normalised over the mask.
Crop MaskCrop(const RenderedView& view, CchNormalisation method) {
  RequireView(view);
  Crop crop;
  crop.rect = MaskBounds(view);
  if (crop.rect.empty()) throw DescriptorError("the mask has no object pixels");
  const RgbImageView image = ImageOf(view);
  CropNormalised(image, view.mask.data(), crop.rect,
                 ImageColourMap(image, view.mask.data(), method), &crop.rgb, &crop.in);
  return crop;
}

// Every pixel of `window` (clipped to the image), the image normalised as a whole.
Crop WindowCrop(const RgbImageView& image, const PixelRect& window, CchNormalisation method) {
  Crop crop;
  crop.rect = PixelRect{std::max(window.x_begin, 0), std::min(window.x_end, image.width),
                        std::max(window.y_begin, 0), std::min(window.y_end, image.height)};
  if (crop.rect.empty()) throw DescriptorError("the window does not overlap the image");
  CropNormalised(image, nullptr, crop.rect, ImageColourMap(image, nullptr, method), &crop.rgb,
                 &crop.in);
  return crop;
}

// Palette indices of `object` for the crop (CchModel::kExcluded where not described).
std::vector<uint8_t> CropLabels(const CchModel& palettes, const Crop& crop, size_t object) {
  std::vector<uint8_t> labels(crop.in.size(), CchModel::kExcluded);
  for (size_t i = 0; i < crop.in.size(); ++i)
    if (crop.in[i] != 0) labels[i] = palettes.QuantiseColour(crop.rgb.data() + 3 * i, object);
  return labels;
}

// One block per object `first`..`last` - 1 of the crop, one after another.
std::vector<float> CropBlocks(const CchModel& palettes, const Crop& crop, size_t first, size_t last,
                              const cch_internal::BlockCounter& count) {
  std::vector<float> signature;
  for (size_t o = first; o < last; ++o) {
    const std::vector<float> block =
        count(CropLabels(palettes, crop, o), crop.rect.width(), crop.rect.height());
    signature.insert(signature.end(), block.begin(), block.end());
  }
  return signature;
}

}  // namespace

namespace cch_internal {

std::vector<float> TrainingSignature(const CchModel& palettes, const RenderedView& view,
                                     size_t object, const BlockCounter& count) {
  EVALRUN_CHECK(object < palettes.objects(), "object index out of range");
  const Crop crop = MaskCrop(view, palettes.options().colour.normalisation);
  const std::vector<float> block = CropBlocks(palettes, crop, object, object + 1, count);
  std::vector<float> signature(block.size() * palettes.objects(), 0.0f);
  std::copy(block.begin(), block.end(),
            signature.begin() + static_cast<std::ptrdiff_t>(object * block.size()));
  return signature;
}

std::vector<float> MaskQuerySignature(const CchModel& palettes, const RenderedView& view,
                                      const BlockCounter& count) {
  return CropBlocks(palettes, MaskCrop(view, palettes.options().colour.normalisation), 0,
                    palettes.objects(), count);
}

std::vector<float> WindowQuerySignature(const CchModel& palettes, const RgbImageView& image,
                                        const PixelRect& window, std::optional<size_t> object,
                                        const BlockCounter& count) {
  if (object) EVALRUN_CHECK(*object < palettes.objects(), "object index out of range");
  const Crop crop = WindowCrop(image, window, palettes.options().colour.normalisation);
  return object ? CropBlocks(palettes, crop, *object, *object + 1, count)
                : CropBlocks(palettes, crop, 0, palettes.objects(), count);
}

std::vector<float> BlockOf(const std::vector<float>& signature, size_t object, size_t block_size,
                           size_t objects, const char* expected) {
  EVALRUN_CHECK(object < objects, "object index out of range");
  if (signature.size() == block_size) return signature;
  EVALRUN_CHECK(signature.size() == block_size * objects, expected);
  const auto begin = signature.begin() + static_cast<std::ptrdiff_t>(object * block_size);
  return std::vector<float>(begin, begin + static_cast<std::ptrdiff_t>(block_size));
}

std::vector<uint8_t> ImageLabels(const CchModel& palettes, const RgbImageView& image,
                                 size_t object) {
  const std::vector<uint8_t> normalised =
      NormaliseColours(image, nullptr, palettes.options().colour.normalisation);
  return palettes.Quantise({normalised.data(), image.width, image.height}, object);
}

Signature DescribeObservation(
    std::string_view descriptor, std::string_view no_image, const CchModel& palettes,
    const Observation& observation,
    const std::function<std::vector<float>(const RenderedView&, std::optional<size_t>)>& describe) {
  if (observation.view == nullptr) descriptors_internal::Fail(descriptor, observation, no_image);
  if (palettes.objects() == 0)
    descriptors_internal::Fail(descriptor, observation,
                               "no palettes: fit the descriptor to training views first");
  Signature signature;
  try {
    std::optional<size_t> object;
    if (!observation.training_object.empty()) {
      object = palettes.ObjectIndex(observation.training_object);
      if (!object)
        throw DescriptorError("no palette was fitted for training object " +
                              observation.training_object);
    }
    signature.histograms.push_back(describe(*observation.view, object));
  } catch (const DescriptorError& e) {
    descriptors_internal::Fail(descriptor, observation, e.what());
  }
  return signature;
}

}  // namespace cch_internal

CchModel::CchModel(const CchOptions& options) : options_(options) {
  options_.Check();
  for (const CchPalette& palette : options_.colour.palettes)
    tables_.push_back(
        cch_internal::PaletteTable(palette.colours, options_.colour.max_colour_distance));
}

std::optional<size_t> CchModel::ObjectIndex(std::string_view object_id) const {
  for (size_t o = 0; o < objects(); ++o)
    if (object_id == options_.colour.palettes[o].object) return o;
  return std::nullopt;
}

size_t CchModel::block_size() const {
  const size_t k = static_cast<size_t>(labels());
  return k * (k + 1) / 2 * static_cast<size_t>(options_.distance_bins);
}

uint8_t CchModel::QuantiseColour(const uint8_t* rgb, size_t object) const {
  return tables_[object]
                [static_cast<size_t>(((rgb[0] >> 3) << 10) | ((rgb[1] >> 3) << 5) | (rgb[2] >> 3))];
}

std::vector<uint8_t> CchModel::Quantise(const RgbImageView& normalised, size_t object) const {
  EVALRUN_CHECK(object < objects(), "object index out of range");
  const size_t n = static_cast<size_t>(normalised.width) * static_cast<size_t>(normalised.height);
  std::vector<uint8_t> labels(n);
  for (size_t i = 0; i < n; ++i) labels[i] = QuantiseColour(normalised.rgb + 3 * i, object);
  return labels;
}

std::vector<float> CchModel::Block(const std::vector<uint8_t>& labels, int width, int height,
                                   bool all_pairs) const {
  const int k = this->labels();
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  EVALRUN_CHECK(labels.size() == n, "one label per pixel expected");
  const size_t triangle = static_cast<size_t>(k) * static_cast<size_t>(k + 1) / 2;
  std::vector<double> bins(block_size(), 0.0);
  const int bins_d = options_.distance_bins;
  if (all_pairs && bins_d == 1) {
    // All pairs from the colour counts: n_a n_b for a < b, n_a (n_a - 1) / 2 for a = b.
    std::vector<double> count(static_cast<size_t>(k), 0.0);
    for (uint8_t label : labels)
      if (label != kExcluded) count[label] += 1;
    for (int a = 0; a < k; ++a) {
      bins[PairIndex(a, a, k)] = count[a] * (count[a] - 1) / 2;
      for (int b = a + 1; b < k; ++b) bins[PairIndex(a, b, k)] = count[a] * count[b];
    }
  } else if (bins_d == 1) {
    // The d_max pairs by running box counts. sum_p B(p) over every described pixel p (colour
    // a) of its box counts B counts every pair from both ends, so H[a][b] (a != b) is the
    // unordered count and H[a][a] twice it.
    std::vector<int64_t> h(static_cast<size_t>(k) * k, 0);
    cch_internal::VisitPairBoxes(labels, width, height, k, options_.d_max, height, width,
                                 [&](int, int, int a, const int32_t* box) {
                                   int64_t* target = h.data() + static_cast<size_t>(a) * k;
                                   for (int j = 0; j < k; ++j) target[j] += box[j];
                                   target[a] -= 1;  // p is in its own box
                                 });
    for (int a = 0; a < k; ++a) {
      bins[PairIndex(a, a, k)] = static_cast<double>(h[static_cast<size_t>(a) * k + a]) / 2;
      for (int b = a + 1; b < k; ++b) bins[PairIndex(a, b, k)] = static_cast<double>(h[a * k + b]);
    }
  } else {
    // Distance bins: each unordered pair once from its first pixel in raster order.
    const int r = options_.d_max - 1;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const uint8_t a = labels[static_cast<size_t>(y) * width + x];
        if (a == kExcluded) continue;
        for (int dy = 0; dy <= r && y + dy < height; ++dy) {
          for (int dx = dy == 0 ? 1 : -r; dx <= r; ++dx) {
            const int qx = x + dx;
            if (qx < 0 || qx >= width) continue;
            const uint8_t b = labels[static_cast<size_t>(y + dy) * width + qx];
            if (b == kExcluded) continue;
            const int distance = std::max(std::abs(dx), dy);
            const int bin = (distance - 1) * bins_d / r;
            bins[static_cast<size_t>(bin) * triangle + PairIndex(a, b, k)] += 1;
          }
        }
      }
    }
  }
  double total = 0;
  for (double b : bins) total += b;
  if (!(total > 0)) throw DescriptorError("fewer than two pixels to pair");
  std::vector<float> block(bins.size());
  for (size_t i = 0; i < bins.size(); ++i) block[i] = static_cast<float>(bins[i] / total);
  return block;
}

namespace {

// A query's blocks: the d_max pairs.
cch_internal::BlockCounter QueryBlock(const CchModel& model) {
  return [&model](const std::vector<uint8_t>& labels, int width, int height) {
    return model.Block(labels, width, height, false);
  };
}

}  // namespace

std::vector<float> CchModel::TrainingSignature(const RenderedView& view, size_t object) const {
  // Distance bins need the d_max rule in training too (see the header).
  const bool all_pairs = options_.train_pairs == CchTrainPairs::kAll && options_.distance_bins == 1;
  return cch_internal::TrainingSignature(
      *this, view, object, [&](const std::vector<uint8_t>& labels, int width, int height) {
        return Block(labels, width, height, all_pairs);
      });
}

std::vector<float> CchModel::MaskQuerySignature(const RenderedView& view) const {
  return cch_internal::MaskQuerySignature(*this, view, QueryBlock(*this));
}

std::vector<float> CchModel::WindowQuerySignature(const RgbImageView& image,
                                                  const PixelRect& window) const {
  return cch_internal::WindowQuerySignature(*this, image, window, std::nullopt, QueryBlock(*this));
}

std::vector<float> CchModel::WindowQueryBlock(const RgbImageView& image, const PixelRect& window,
                                              size_t object) const {
  return cch_internal::WindowQuerySignature(*this, image, window, object, QueryBlock(*this));
}

std::vector<float> CchModel::BlockOf(const std::vector<float>& signature, size_t object) const {
  return cch_internal::BlockOf(signature, object, block_size(), objects(),
                               "a CCH signature or one block expected");
}

std::unique_ptr<Descriptor> CreateCch(const CchOptions& options) {
  options.Check();
  return std::make_unique<cch_internal::PaletteDescriptor<CchModel>>(
      options, "cch",
      "no image: CCH describes the view's rgb and mask, and this observation is a cloud only");
}

const CchModel* CchModelOf(const Descriptor& descriptor) {
  return cch_internal::ModelOf<CchModel>(descriptor, "cch");
}

}  // namespace evalrun
