#pragma once

// Perturbations of the scene lighting, applied before rendering (RenderSetup::lighting). The
// renderer shades display values directly (renderer.h: out = albedo * light, no gamma), so a
// factor k on linear light is applied as k^(1/2.2) on the lights: with a 2.2 power curve that is
// exactly the display value of k times the linear radiance.

#include <Eigen/Core>

#include "perturb/perturbation.h"

namespace evalrun {

// `colour_temperature`: the light sources are blackbodies of `kelvin` while the camera's white
// balance stays fixed for white_balance_kelvin (6500 K): lower temperatures tint the image
// orange, higher ones blue. The blackbody chromaticity is the Planckian-locus cubic spline of
// Kim et al. (2002; valid 1667..25000 K), turned into linear sRGB (IEC 61966-2-1 matrix) and
// divided by the white-balance temperature's, then scaled to unit luminance (Rec. 709 weights)
// so the illuminance stays the same and only the colour changes. Multiplies the ambient term and
// every light's colour.
// Record: "r_gain", "g_gain", "b_gain" (the display-space factors applied).
struct ColourTemperatureOptions {
  double kelvin = 6500.0;
  double white_balance_kelvin = 6500.0;

  template <class V>
  void VisitFields(V& v) {
    v("kelvin", kelvin, "colour temperature of the lights, kelvin");
    v("white_balance_kelvin", white_balance_kelvin, "the camera's fixed white balance, kelvin");
  }
  void Check() const {
    CheckRange("kelvin", kelvin, 1667, 25000);
    CheckRange("white_balance_kelvin", white_balance_kelvin, 1667, 25000);
  }
};

class ColourTemperature : public PerturbationWithOptions<ColourTemperatureOptions> {
 public:
  static constexpr const char* kType = "colour_temperature";
  explicit ColourTemperature(const Options& options);
  std::string_view name() const override { return kType; }
  bool ChangesRenderSetup() const override { return true; }
  void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const override;
  // The display-space factors applied to the lights.
  const Eigen::Vector3d& gains() const { return gains_; }

 private:
  Eigen::Vector3d gains_;
};

// Linear sRGB of a blackbody at `kelvin`, with luminance Y = 1 (unclamped).
Eigen::Vector3d BlackbodyLinearSrgb(double kelvin);

// `ambient_ratio`: moves light between the ambient term and the lights, keeping their sum
// (mean ambient factor + sum of light intensities), so a surface facing a headlight keeps its
// brightness while shading contrast changes: ratio 1 is flat, shapeless light, 0 pure
// directional light with black shadows. Without lights only the ambient term remains.
// Record: "ratio" (the achieved ambient share).
struct AmbientRatioOptions {
  double ratio = 0.3;

  template <class V>
  void VisitFields(V& v) {
    v("ratio", ratio, "ambient share of the total light, 0..1 (the default lighting has 0.3)");
  }
  void Check() const { CheckRange("ratio", ratio, 0, 1); }
};

class AmbientRatio : public PerturbationWithOptions<AmbientRatioOptions> {
 public:
  static constexpr const char* kType = "ambient_ratio";
  explicit AmbientRatio(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  bool ChangesRenderSetup() const override { return true; }
  void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const override;
};

// `light_direction`: turns every directional light (in the camera frame) to come from
// angle_deg off the optical axis, from image azimuth azimuth_deg (0 = from the image's right,
// 90 = from below, as image y points down), or from a uniformly random azimuth. Point lights are
// left alone. Record: "azimuth_deg", "lights" (how many were turned).
struct LightDirectionOptions {
  double angle_deg = 0.0;
  double azimuth_deg = 0.0;
  bool random_azimuth = false;

  template <class V>
  void VisitFields(V& v) {
    v("angle_deg", angle_deg, "angle between the light and the optical axis, degrees");
    v("azimuth_deg", azimuth_deg,
      "image-plane direction the light comes from, degrees from +x (right) towards +y (down)");
    v("random_azimuth", random_azimuth, "draw the azimuth uniformly at random instead");
  }
  void Check() const {
    CheckRange("angle_deg", angle_deg, 0, 89);
    CheckRange("azimuth_deg", azimuth_deg, -360, 360);
  }
};

class LightDirection : public PerturbationWithOptions<LightDirectionOptions> {
 public:
  static constexpr const char* kType = "light_direction";
  explicit LightDirection(const Options& options) : PerturbationWithOptions(options) {}
  std::string_view name() const override { return kType; }
  bool ChangesRenderSetup() const override { return true; }
  void BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const override;
};

}  // namespace evalrun
