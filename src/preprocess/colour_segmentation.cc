#include "preprocess/colour_segmentation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

// Boost.Graph's edge iterators trip GCC's -Wmaybe-uninitialized once inlined (a false
// positive inside boost): silenced for these headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#pragma GCC diagnostic pop

#include "config/check.h"
#include "util/error.h"

namespace evalrun {
namespace {

float SrgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float LabF(float t) {
  constexpr float kDelta = 6.f / 29.f;
  return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3 * kDelta * kDelta) + 4.f / 29.f;
}

// The graph of the CRF: boost's Boykov-Kolmogorov max-flow over an adjacency list.
using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
using Graph = boost::adjacency_list<
    boost::vecS, boost::vecS, boost::directedS,
    boost::property<boost::vertex_index_t, long,
                    boost::property<boost::vertex_color_t, boost::default_color_type,
                                    boost::property<boost::vertex_distance_t, long,
                                                    boost::property<boost::vertex_predecessor_t,
                                                                    Traits::edge_descriptor>>>>,
    boost::property<
        boost::edge_capacity_t, double,
        boost::property<boost::edge_residual_capacity_t, double,
                        boost::property<boost::edge_reverse_t, Traits::edge_descriptor>>>>;

// Adds u -> v with capacity `forward` and v -> u with `backward`, each the other's reverse.
void AddEdgePair(Graph& graph, size_t u, size_t v, double forward, double backward) {
  auto capacity = boost::get(boost::edge_capacity, graph);
  auto reverse = boost::get(boost::edge_reverse, graph);
  const auto e = boost::add_edge(u, v, graph).first;
  const auto r = boost::add_edge(v, u, graph).first;
  capacity[e] = forward;
  capacity[r] = backward;
  reverse[e] = r;
  reverse[r] = e;
}

// Unary costs are -log of the posterior, capped so a certain pixel does not get an infinite
// capacity.
constexpr double kMaxUnary = 20;
double Cost(double probability) {
  return std::min(kMaxUnary, -std::log(std::max(probability, 1e-12)));
}

}  // namespace

void ColourSegmentationOptions::Check() const {
  CheckRange("lightness_bins", lightness_bins, 1, 256);
  CheckRange("chroma_bins", chroma_bins, 1, 256);
  CheckRange("threshold", threshold, 0, 1);
  CheckRange("foreground_prior", foreground_prior, 1e-6, 1 - 1e-6);
  CheckRange("background_uniform", background_uniform, 1e-6, 1);
  CheckRange("pairwise_weight", pairwise_weight, 0, 1e6);
  CheckPositive("contrast_sigma", contrast_sigma);
  CheckRange("crf_margin_px", crf_margin_px, 0, 100000);
  CheckRange("min_pixels", min_pixels, 1, 1e8);
}

Eigen::Vector3f RgbToLab(const Rgb8& rgb) {
  const float r = SrgbToLinear(rgb[0] / 255.f), g = SrgbToLinear(rgb[1] / 255.f),
              b = SrgbToLinear(rgb[2] / 255.f);
  // sRGB -> XYZ (D65), normalised by the white point.
  const float x = (0.4124564f * r + 0.3575761f * g + 0.1804375f * b) / 0.95047f;
  const float y = 0.2126729f * r + 0.7151522f * g + 0.0721750f * b;
  const float z = (0.0193339f * r + 0.1191920f * g + 0.9503041f * b) / 1.08883f;
  const float fx = LabF(x), fy = LabF(y), fz = LabF(z);
  return Eigen::Vector3f(116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz));
}

ColourModel::ColourModel(const ColourSegmentationOptions& options) : options_(options) {
  options_.Check();
  const size_t bins =
      static_cast<size_t>(options.lightness_bins) * options.chroma_bins * options.chroma_bins;
  foreground_.assign(bins, 0);
  background_.assign(bins, 0);
}

size_t ColourModel::Bin(const Rgb8& colour) const {
  const Eigen::Vector3f lab = RgbToLab(colour);
  auto quantise = [](float value, float lo, float hi, int bins) {
    const int bin = static_cast<int>((value - lo) / (hi - lo) * static_cast<float>(bins));
    return static_cast<size_t>(std::clamp(bin, 0, bins - 1));
  };
  const size_t l = quantise(lab[0], 0, 100, options_.lightness_bins);
  const size_t a = quantise(lab[1], -110, 110, options_.chroma_bins);
  const size_t b = quantise(lab[2], -110, 110, options_.chroma_bins);
  const size_t c = static_cast<size_t>(options_.chroma_bins);
  return (l * c + a) * c + b;
}

void ColourModel::AddForeground(const Rgb8& colour, double weight) {
  foreground_[Bin(colour)] += weight;
  foreground_total_ += weight;
}

void ColourModel::AddBackground(const Rgb8& colour, double weight) {
  background_[Bin(colour)] += weight;
  background_total_ += weight;
}

void ColourModel::Merge(const ColourModel& other, bool as_foreground) {
  EVALRUN_CHECK(other.foreground_.size() == foreground_.size(),
                "colour model: merging models with different bins");
  std::vector<double>& into = as_foreground ? foreground_ : background_;
  for (size_t i = 0; i < into.size(); ++i) into[i] += other.foreground_[i];
  (as_foreground ? foreground_total_ : background_total_) += other.foreground_total_;
}

void ColourModel::Add(const std::vector<uint8_t>& rgb, const std::vector<uint8_t>& mask,
                      const std::vector<uint8_t>& background_mask) {
  EVALRUN_CHECK(rgb.size() == 3 * mask.size(), "colour model: image and mask sizes differ");
  EVALRUN_CHECK(background_mask.empty() || background_mask.size() == mask.size(),
                "colour model: background mask size differs");
  for (size_t i = 0; i < mask.size(); ++i) {
    const Rgb8 colour{rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]};
    if (mask[i] != 0)
      AddForeground(colour);
    else if (background_mask.empty() || background_mask[i] != 0)
      AddBackground(colour);
  }
}

float ColourModel::Posterior(const Rgb8& colour) const {
  const size_t bin = Bin(colour);
  const double bins = static_cast<double>(foreground_.size());
  // Foreground: the object's colours, barely smoothed. Background: what was seen, mixed with a
  // uniform share for the colours no training image showed (the test scene's clutter, table,
  // sky), so a colour seen in neither is background rather than a coin toss.
  constexpr double kForegroundPseudoCount = 0.01;
  const double likelihood_fg = (foreground_[bin] + kForegroundPseudoCount) /
                               (foreground_total_ + kForegroundPseudoCount * bins);
  const double uniform = options_.background_uniform;
  const double seen = background_total_ > 0 ? background_[bin] / background_total_ : 0.0;
  const double likelihood_bg =
      (background_total_ > 0 ? (1 - uniform) * seen + uniform / bins : 1 / bins);
  const double prior = options_.foreground_prior;
  return static_cast<float>(prior * likelihood_fg /
                            (prior * likelihood_fg + (1 - prior) * likelihood_bg));
}

ColourSegmentation SegmentByColour(const std::vector<uint8_t>& rgb, int width, int height,
                                   const ColourModel& model, const std::vector<uint8_t>& valid) {
  const ColourSegmentationOptions& options = model.options();
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  EVALRUN_CHECK(rgb.size() == 3 * pixels, "colour segmentation: image size differs");
  EVALRUN_CHECK(valid.empty() || valid.size() == pixels, "colour segmentation: valid size");
  ColourSegmentation out;
  out.mask.assign(pixels, 0);
  std::vector<float> posterior(pixels, 0.f);
  int x_lo = width, x_hi = -1, y_lo = height, y_hi = -1;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      if (!valid.empty() && valid[i] == 0) continue;
      posterior[i] = model.Posterior({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
      if (posterior[i] > options.threshold) {
        out.mask[i] = 255;
        ++out.thresholded_pixels;
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
        y_lo = std::min(y_lo, y);
        y_hi = std::max(y_hi, y);
      }
    }
  }

  if (options.crf && out.thresholded_pixels > 0) {
    // The graph over the foreground's box grown by the margin; outside it the threshold stands.
    x_lo = std::max(0, x_lo - options.crf_margin_px);
    y_lo = std::max(0, y_lo - options.crf_margin_px);
    x_hi = std::min(width - 1, x_hi + options.crf_margin_px);
    y_hi = std::min(height - 1, y_hi + options.crf_margin_px);
    const int w = x_hi - x_lo + 1, h = y_hi - y_lo + 1;
    const size_t nodes = static_cast<size_t>(w) * h;
    Graph graph(nodes + 2);
    const size_t source = nodes, sink = nodes + 1;  // source side = foreground
    std::vector<Eigen::Vector3f> lab(nodes);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y + y_lo) * width + (x + x_lo);
        lab[static_cast<size_t>(y) * w + x] =
            RgbToLab({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
      }
    const double s2 = options.contrast_sigma * options.contrast_sigma;
    auto pairwise = [&](size_t a, size_t b) {
      const double d2 = static_cast<double>((lab[a] - lab[b]).squaredNorm());
      return options.pairwise_form == PairwiseForm::kContrast
                 ? options.pairwise_weight * std::exp(-d2 / (2 * s2))
                 : options.pairwise_weight * d2 / s2;
    };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t node = static_cast<size_t>(y) * w + x;
        const size_t i = static_cast<size_t>(y + y_lo) * width + (x + x_lo);
        const bool has_surface = valid.empty() || valid[i] != 0;
        const double p = has_surface ? posterior[i] : 0.0;
        // Cutting source -> node labels it background: that costs D(background).
        AddEdgePair(graph, source, node, Cost(1 - p), 0);
        AddEdgePair(graph, node, sink, Cost(p), 0);
        if (x + 1 < w) {
          const double c = pairwise(node, node + 1);
          AddEdgePair(graph, node, node + 1, c, c);
        }
        if (y + 1 < h) {
          const double c = pairwise(node, node + w);
          AddEdgePair(graph, node, node + w, c, c);
        }
      }
    }
    boost::boykov_kolmogorov_max_flow(graph, source, sink);
    auto colour = boost::get(boost::vertex_color, graph);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t node = static_cast<size_t>(y) * w + x;
        const size_t i = static_cast<size_t>(y + y_lo) * width + (x + x_lo);
        // Black: reachable from the source in the residual graph, the foreground side. A pixel
        // without a surface stays background whatever its neighbours pull.
        const bool has_surface = valid.empty() || valid[i] != 0;
        out.mask[i] = has_surface && colour[node] == boost::black_color ? 255 : 0;
      }
  }

  // Components, 4-connected, by flood fill; then the small ones dropped and the rest ranked.
  std::vector<int32_t> raw(pixels, 0);
  std::vector<size_t> sizes;
  std::vector<size_t> stack;
  for (size_t start = 0; start < pixels; ++start) {
    if (out.mask[start] == 0 || raw[start] != 0) continue;
    const int32_t label = static_cast<int32_t>(sizes.size()) + 1;
    size_t count = 0;
    stack.assign(1, start);
    raw[start] = label;
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      ++count;
      const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
      const size_t neighbours[4] = {x > 0 ? i - 1 : i, x + 1 < width ? i + 1 : i,
                                    y > 0 ? i - width : i, y + 1 < height ? i + width : i};
      for (size_t j : neighbours)
        if (j != i && out.mask[j] != 0 && raw[j] == 0) {
          raw[j] = label;
          stack.push_back(j);
        }
    }
    sizes.push_back(count);
  }
  std::vector<int32_t> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int32_t a, int32_t b) { return sizes[a] > sizes[b]; });
  std::vector<int32_t> rank(sizes.size(), 0);
  for (size_t k = 0; k < order.size(); ++k) {
    if (sizes[order[k]] < static_cast<size_t>(options.min_pixels)) break;
    rank[order[k]] = static_cast<int32_t>(k) + 1;
    out.component_pixels.push_back(sizes[order[k]]);
  }
  out.labels.assign(pixels, 0);
  for (size_t i = 0; i < pixels; ++i) {
    if (raw[i] == 0) continue;
    out.labels[i] = rank[raw[i] - 1];
    if (out.labels[i] == 0) out.mask[i] = 0;
  }
  return out;
}

}  // namespace evalrun
