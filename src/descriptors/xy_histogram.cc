#include "descriptors/xy_histogram.h"

#include <algorithm>
#include <string>

#include "config/check.h"
#include "util/error.h"

namespace evalrun {

void XyHistogramOptions::Check() const {
  colour.Check();
  CheckRange("strips", strips, 1, 256);
}

namespace {

CchOptions PaletteOptions(const XyHistogramOptions& options) {
  options.Check();
  CchOptions cch;
  cch.colour = options.colour;
  return cch;
}

}  // namespace

XyHistogramModel::XyHistogramModel(const XyHistogramOptions& options)
    : options_(options), palettes_(PaletteOptions(options)) {}

size_t XyHistogramModel::block_size() const {
  return 2 * static_cast<size_t>(options_.strips) * static_cast<size_t>(options_.colour.labels());
}

std::vector<float> XyHistogramModel::Block(const std::vector<uint8_t>& labels, int width,
                                           int height) const {
  EVALRUN_CHECK(labels.size() == static_cast<size_t>(width) * static_cast<size_t>(height),
                "one label per pixel expected");
  const int k = options_.colour.labels(), strips = options_.strips;
  std::vector<int64_t> counts(block_size(), 0);
  int64_t n = 0;
  for (int y = 0; y < height; ++y) {
    const size_t y_strip = static_cast<size_t>(static_cast<int64_t>(y) * strips / height);
    for (int x = 0; x < width; ++x) {
      const uint8_t a = labels[static_cast<size_t>(y) * width + x];
      if (a == CchModel::kExcluded) continue;
      const size_t x_strip = static_cast<size_t>(static_cast<int64_t>(x) * strips / width);
      ++counts[x_strip * k + a];
      ++counts[(static_cast<size_t>(strips) + y_strip) * k + a];
      ++n;
    }
  }
  if (n == 0) throw DescriptorError("no pixels to describe");
  std::vector<float> block(counts.size());
  const double scale = 1.0 / (2.0 * static_cast<double>(n));
  for (size_t i = 0; i < counts.size(); ++i)
    block[i] = static_cast<float>(static_cast<double>(counts[i]) * scale);
  return block;
}

namespace {

// The model's blocks, for the signatures cch_internal lays out.
cch_internal::BlockCounter Counter(const XyHistogramModel& model) {
  return [&model](const std::vector<uint8_t>& labels, int width, int height) {
    return model.Block(labels, width, height);
  };
}

}  // namespace

std::vector<float> XyHistogramModel::TrainingSignature(const RenderedView& view,
                                                       size_t object) const {
  return cch_internal::TrainingSignature(palettes_, view, object, Counter(*this));
}

std::vector<float> XyHistogramModel::MaskQuerySignature(const RenderedView& view) const {
  return cch_internal::MaskQuerySignature(palettes_, view, Counter(*this));
}

std::vector<float> XyHistogramModel::WindowQueryBlock(const RgbImageView& image,
                                                      const PixelRect& window,
                                                      size_t object) const {
  return cch_internal::WindowQuerySignature(palettes_, image, window, object, Counter(*this));
}

std::vector<float> XyHistogramModel::BlockOf(const std::vector<float>& signature,
                                             size_t object) const {
  return cch_internal::BlockOf(signature, object, block_size(), objects(),
                               "an X-Y signature or one block expected");
}

namespace {

// First pixel of strip i of `length` pixels cut into `strips`: Block puts pixel x in strip
// floor(x strips / length), so strip i starts at ceil(i length / strips).
int StripBegin(int i, int length, int strips) { return (i * length + strips - 1) / strips; }

}  // namespace

CchSearchResult SearchXyHistogram(const XyHistogramModel& model, size_t object,
                                  const RgbImageView& image,
                                  const std::vector<std::vector<float>>& references,
                                  const CchSearchOptions& options) {
  const std::vector<std::vector<float>> blocks = cch_search_internal::ReferenceBlocks(
      references, object, model.block_size(), model.objects(), "SearchXyHistogram");
  CchSearchResult result;
  result.votes = cch_search_internal::EmptyVoteMatrix(image.width, image.height, options);
  CchVoteMatrix& votes = result.votes;
  const std::vector<uint8_t> labels = cch_internal::ImageLabels(model.palettes(), image, object);

  const int k = model.options().colour.labels(), strips = model.options().strips;
  const int w = options.window_width, h = options.window_height;
  const size_t row_stride = static_cast<size_t>(image.width + 1) * k;
  // prefix[j]: per horizontal strip j of the current window row, column-prefix colour counts:
  // entry (x, a) = pixels of colour a in columns [0, x) of the strip's rows.
  std::vector<std::vector<int32_t>> prefix(static_cast<size_t>(strips),
                                           std::vector<int32_t>(row_stride, 0));
  std::vector<float> window(model.block_size());
  const double scale = 1.0 / (2.0 * static_cast<double>(w) * h);
  for (int row = 0; row < votes.rows; ++row) {
    const int y0 = row * options.stride;
    for (int j = 0; j < strips; ++j) {
      std::vector<int32_t>& p = prefix[static_cast<size_t>(j)];
      std::fill(p.begin(), p.end(), 0);
      const int y_begin = y0 + StripBegin(j, h, strips), y_end = y0 + StripBegin(j + 1, h, strips);
      for (int y = y_begin; y < y_end; ++y) {
        const uint8_t* line = labels.data() + static_cast<size_t>(y) * image.width;
        for (int x = 0; x < image.width; ++x) ++p[static_cast<size_t>(x + 1) * k + line[x]];
      }
      for (int x = 1; x <= image.width; ++x) {
        int32_t* here = p.data() + static_cast<size_t>(x) * k;
        const int32_t* before = here - k;
        for (int a = 0; a < k; ++a) here[a] += before[a];
      }
    }
    for (int col = 0; col < votes.cols; ++col) {
      const int x0 = col * options.stride;
      std::fill(window.begin(), window.end(), 0.0f);
      for (int j = 0; j < strips; ++j) {
        const std::vector<int32_t>& p = prefix[static_cast<size_t>(j)];
        for (int i = 0; i < strips; ++i) {  // X strip i gets strip j's share of its columns
          const int32_t* end =
              p.data() + static_cast<size_t>(x0 + StripBegin(i + 1, w, strips)) * k;
          const int32_t* begin = p.data() + static_cast<size_t>(x0 + StripBegin(i, w, strips)) * k;
          float* out = window.data() + static_cast<size_t>(i) * k;
          for (int a = 0; a < k; ++a) out[a] += static_cast<float>(end[a] - begin[a]);
        }
        const int32_t* end = p.data() + static_cast<size_t>(x0 + w) * k;
        const int32_t* begin = p.data() + static_cast<size_t>(x0) * k;
        float* out = window.data() + static_cast<size_t>(strips + j) * k;
        for (int a = 0; a < k; ++a) out[a] = static_cast<float>(end[a] - begin[a]);
      }
      for (float& v : window) v = static_cast<float>(v * scale);
      votes.votes[static_cast<size_t>(row) * votes.cols + col] =
          cch_search_internal::BestVote(window, blocks);
    }
  }
  result.candidates = CandidateWindows(votes, options);
  return result;
}

std::unique_ptr<Descriptor> CreateXyHistogram(const XyHistogramOptions& options) {
  options.Check();
  return std::make_unique<cch_internal::PaletteDescriptor<XyHistogramModel>>(
      options, "xy_histogram",
      "no image: X-Y histograms describe the view's rgb and mask, and this observation is a "
      "cloud only");
}

const XyHistogramModel* XyHistogramModelOf(const Descriptor& descriptor) {
  return cch_internal::ModelOf<XyHistogramModel>(descriptor, "xy_histogram");
}

namespace cch_internal {

template <>
CchSearchResult PaletteDescriptor<XyHistogramModel>::Search(
    size_t object, const RgbImageView& image, const std::vector<std::vector<float>>& references,
    const CchSearchOptions& options) const {
  return SearchXyHistogram(model_, object, image, references, options);
}

}  // namespace cch_internal

}  // namespace evalrun
