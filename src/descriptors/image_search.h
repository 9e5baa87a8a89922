#pragma once

// The capability of a descriptor that can search a whole colour image for an object (CCH and
// the X-Y colour histograms: the window search of Ekvall, Hoffmann and Kragic, IROS 2003), as
// Descriptor::image_search() offers it. The image-search pipeline localises the test object
// and describes the found window through it; other descriptors return null there.

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

namespace evalrun {

struct CchSearchOptions;  // descriptors/cch_search.h
struct CchSearchResult;
struct PixelRect;  // descriptors/cch.h
struct RgbImageView;
struct RenderedView;  // render/renderer.h

class ImageSearch {
 public:
  virtual ~ImageSearch() = default;
  // The index of `object_id`'s palette; nullopt when none was fitted for it.
  virtual std::optional<size_t> ObjectIndex(std::string_view object_id) const = 0;
  // The window search of `image` for palette `object` with its training signatures
  // `references` (SearchCch's contract, cch_search.h).
  virtual CchSearchResult Search(size_t object, const RgbImageView& image,
                                 const std::vector<std::vector<float>>& references,
                                 const CchSearchOptions& options) const = 0;
  // Palette `object`'s block of `window` (the image normalised as a whole), zeros in the
  // other blocks: as long as a signature.
  virtual std::vector<float> WindowSignature(const RgbImageView& image, const PixelRect& window,
                                             size_t object) const = 0;
  // A query over the view's mask pixels (normalised over the mask), every block.
  virtual std::vector<float> MaskQuerySignature(const RenderedView& view) const = 0;
};

}  // namespace evalrun
