#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "perturb/perturbation.h"

namespace evalrun {

// `jpeg`: the colour image saved as a JPEG of `quality` (1-100, libjpeg's scale through
// OpenCV) and read back, as a camera streaming compressed frames delivers it: 8x8 block
// artifacts, ringing at edges, chroma bleeding (ImageNet-C's "JPEG compression"; level 3 of the
// corruption suite ~ quality 50, a typical webcam stream). Deterministic: no random draw.
//   rgb: the decoded image;
//   depth, mask, rectangle: unchanged.
// Only the 16 px-aligned rectangle around the non-black pixels, with a black border of 16 px,
// is coded: JPEG codes those blocks exactly as it would within the whole image, and the black
// blocks outside come back as one colour (black, or (1, 1, 1) at qualities whose DC step does
// not divide the black level, 70 among them), so the result is the whole image's (a test holds
// the two equal at every quality).
// Record: "psnr_db" (of the decoded image against the original, over the whole image; 99 when
// they are equal).
struct JpegOptions {
  int quality = 50;

  template <class V>
  void VisitFields(V& v) {
    v("quality", quality, "JPEG quality, 1 (worst) to 100");
  }
  void Check() const { CheckRange("quality", quality, 1, 100); }
};

class Jpeg : public PerturbationWithOptions<JpegOptions> {
 public:
  static constexpr const char* kType = "jpeg";
  explicit Jpeg(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

 private:
  // Codes the crop [x0, x1) x [y0, y1) in place; returns its squared error.
  double CodeCrop(int x0, int y0, int x1, int y1, RenderedView* view) const;
  // What a black block decodes to at this quality, when it is one colour (else every block is
  // coded).
  std::optional<std::array<uint8_t, 3>> black_decoded_;
};

}  // namespace evalrun
