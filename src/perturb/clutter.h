#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "perturb/perturbation.h"

namespace evalrun {

// `clutter`: distractors drawn into the view around the object, each a sphere or a box of a
// given colour (by default the look-alike case of the textureless-objects paper: clutter of
// the object's own colour, its blue plastic bags, which colour segmentation cannot tell from
// the object and geometric validation must reject). Each distractor is placed at a random
// angle around the object's image centre, `offset` object radii plus its own radius away
// (measured from the mask centroid with the bounding box's half diagonal as the object's radius,
// so offset >= 1 mostly keeps them apart; a distractor in front may still hide some of the
// object, which the record says), at the object's median depth plus a
// uniform draw from depth_offset_m, and ray-cast exactly (sphere or oriented box), shaded
// Lambertian under a light at the camera with `ambient`.
//   depth: the distractor's depth where it is nearer than what is there (z-test), also on
//          the background;
//   rgb:   its shaded colour on those pixels;
//   mask:  0 where it hides the object;
//   rectangle: grown to include it.
// Record: "pixels" (distractor pixels drawn), "hidden" (object pixels it hid).
struct ClutterOptions {
  enum class Shape { kRandom, kSphere, kBox };
  int count = 2;
  Shape shape = Shape::kRandom;
  std::vector<double> size_m{0.05, 0.12};  // [min, max] diameter or largest box side
  std::vector<double> offset{1.1, 2.0};    // [min, max] in object image radii
  std::vector<double> depth_offset_m{-0.05, 0.10};
  std::array<uint8_t, 3> color{40, 60, 200};
  double color_jitter = 0.1;  // relative, uniform, drawn per channel
  double ambient = 0.35;

  template <class V>
  void VisitFields(V& v) {
    v("count", count, "number of distractors");
    v("shape", shape, "sphere, box (randomly turned) or either at random",
      {{"random", Shape::kRandom}, {"sphere", Shape::kSphere}, {"box", Shape::kBox}});
    v("size_m", size_m, "[min, max] sphere diameter / largest box side, metres");
    v("offset", offset,
      "[min, max] distance of a distractor's image centre from the object's, in object image "
      "radii, beyond the distractor's own radius");
    v("depth_offset_m", depth_offset_m,
      "[min, max] depth of a distractor's centre relative to the object's median depth, metres");
    v("color", color, "distractor colour, 8-bit RGB (the object's own colour: look-alikes)");
    v("color_jitter", color_jitter, "relative uniform jitter of each colour channel");
    v("ambient", ambient, "ambient share of the distractors' shading");
  }
  void Check() const;
};

class Clutter : public PerturbationWithOptions<ClutterOptions> {
 public:
  static constexpr const char* kType = "clutter";
  explicit Clutter(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
