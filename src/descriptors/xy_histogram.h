#pragma once

// X- and Y-colour histograms, the baseline Ekvall, Hoffmann and Kragic (2003) compare CCHs
// with (sec. II, Table I): colour frequencies along columns (X) and rows (Y) rather than over
// the whole image, which keeps a little of the geometry. Here the region described (a training
// view's mask bounding box, a query's mask bounding box, a search window) is cut into `strips`
// equal vertical strips and `strips` equal horizontal ones -- the paper's single rows and
// columns, made independent of the region's size so training and test images of different
// scales compare -- and a block holds, for object o's palette of K colours,
//   [s K + a]            pixels of colour a in vertical strip s (X histogram),
//   [strips K + s K + a] pixels of colour a in horizontal strip s (Y histogram),
// divided by twice the pixel count (the block sums to 1); K counts "other" when enabled.
// Colour normalisation, the k-means palettes (Fit), the "other" colour, the per-object blocks
// and histogram intersection are CCH's (cch.h).

#include <memory>
#include <vector>

#include "descriptors/cch.h"
#include "descriptors/cch_search.h"

namespace evalrun {

struct XyHistogramOptions {
  CchColourOptions colour;
  int strips = 8;

  template <class V>
  void VisitFields(V& v) {
    colour.VisitFields(v);
    v("strips", strips,
      "vertical (X) and horizontal (Y) strips the region is cut into (the paper's rows and "
      "columns, scale-free)");
  }
  void Check() const;
};

std::unique_ptr<Descriptor> CreateXyHistogram(const XyHistogramOptions& options = {});

class XyHistogramModel {
 public:
  explicit XyHistogramModel(const XyHistogramOptions& options);  // throws OptionError

  const XyHistogramOptions& options() const { return options_; }
  const CchModel& palettes() const { return palettes_; }
  size_t objects() const { return palettes_.objects(); }
  size_t block_size() const;
  size_t dimension() const { return block_size() * objects(); }

  // One block over `labels` (width * height palette indices, CchModel::kExcluded = not
  // described), strips over the whole width x height. Throws DescriptorError on no pixels.
  std::vector<float> Block(const std::vector<uint8_t>& labels, int width, int height) const;

  // As CchModel's: training views fill block `object` (mask pixels, normalised over the mask);
  // queries fill every block; windows are cut from the image normalised as a whole.
  std::vector<float> TrainingSignature(const RenderedView& view, size_t object) const;
  std::vector<float> MaskQuerySignature(const RenderedView& view) const;
  std::vector<float> WindowQueryBlock(const RgbImageView& image, const PixelRect& window,
                                      size_t object) const;
  std::vector<float> BlockOf(const std::vector<float>& signature, size_t object) const;

 private:
  XyHistogramOptions options_;
  CchModel palettes_;
};

// The model of an "xy_histogram" descriptor, null for any other descriptor.
const XyHistogramModel* XyHistogramModelOf(const Descriptor& descriptor);

// SearchCch's window search (cch_search.h) with X-Y histograms: each window's exact X-Y block
// (per-strip column prefix counts, no recounting per window) against `references`, then the
// same vote matrix, local maxima, growth by phi and ranking (CandidateWindows).
CchSearchResult SearchXyHistogram(const XyHistogramModel& model, size_t object,
                                  const RgbImageView& image,
                                  const std::vector<std::vector<float>>& references,
                                  const CchSearchOptions& options = {});

namespace cch_internal {
template <>
CchSearchResult PaletteDescriptor<XyHistogramModel>::Search(
    size_t object, const RgbImageView& image, const std::vector<std::vector<float>>& references,
    const CchSearchOptions& options) const;
}  // namespace cch_internal

}  // namespace evalrun
