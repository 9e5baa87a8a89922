#pragma once

#include "perturb/perturbation.h"

namespace evalrun {

// `kinect_noise`: the structured-light depth sensor (Kinect v1) error model, in this order:
//  1. Lateral noise: each depth sample is read from a pixel displaced by round(N(0, s^2)) in x
//     and y (|shift| <= 3 s), s = lateral_sigma_px. Nguyen, Izadi & Lovell, "Modeling Kinect
//     sensor noise for improved 3D reconstruction and tracking" (3DIMPVT 2012) measured a
//     lateral sigma of about 0.8 px for surfaces below ~70 degrees; per-pixel shifted look-ups
//     are how Handa et al. (ICL-NUIM, ICRA 2014) apply it. Object silhouettes become ragged.
//  2. Edge dropout: samples within edge_dropout_px pixels of a depth discontinuity (a jump of
//     more than edge_threshold_m between 4-neighbours, or a neighbour without depth) are lost,
//     as the Kinect loses depth at object borders (projector shadow, mixed pixels).
//  3. Axial noise: N(0, sigma_z^2) with Nguyen et al.'s fit (their eq. for 10..60 degrees),
//     sigma_z(z, theta) = 1.2 mm + 1.9 mm (z - 0.4 m)^2 / m^2
//                         + 0.1 mm / sqrt(z / m) * theta^2 / (pi/2 - theta)^2,
//     theta the angle between the surface normal (from the depth map's neighbours) and the
//     viewing ray, clamped to 80 degrees; the theta term is off with angle_term = false; the
//     whole sigma is scaled by axial_scale.
//  4. Disparity quantisation: the sensor measures disparity d = b f / z in 1/8 pixel steps
//     (Khoshelham & Elberink, Sensors 2012: b = 7.5 cm, f = 580 px), so
//     z' = b f / (round(8 b f / z) / 8); disparity_subpixel 0 turns it off.
//  5. Random dropout: each remaining sample is lost with probability dropout_fraction.
// Only samples with depth > 0 are changed (apart from lateral shifts moving them).
//   depth: as above; rgb, mask: unchanged (the mask stays the object's true silhouette);
//   rectangle: re-fitted to the samples after the shifts.
// Record: "axial_sigma_mm" (mean model sigma over the valid samples), "dropout_fraction"
// (the fraction of samples lost to steps 2 and 5).
struct KinectNoiseOptions {
  double lateral_sigma_px = 0.8;
  double axial_scale = 1.0;
  bool angle_term = true;
  int disparity_subpixel = 8;
  double baseline_m = 0.075;
  double ir_focal_px = 580.0;
  int edge_dropout_px = 1;
  double edge_threshold_m = 0.02;
  double dropout_fraction = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("lateral_sigma_px", lateral_sigma_px,
      "lateral noise: sigma of the per-pixel sample displacement, pixels (0 = off)");
    v("axial_scale", axial_scale, "factor on the axial sigma of Nguyen et al. (0 = off)");
    v("angle_term", angle_term, "include the surface-angle term of the axial sigma");
    v("disparity_subpixel", disparity_subpixel,
      "disparity steps per pixel (Kinect: 8); 0 = no quantisation");
    v("baseline_m", baseline_m, "projector-camera baseline, metres");
    v("ir_focal_px", ir_focal_px, "focal length of the IR camera, pixels");
    v("edge_dropout_px", edge_dropout_px,
      "samples within this many pixels of a depth discontinuity are lost (0 = off)");
    v("edge_threshold_m", edge_threshold_m,
      "depth jump between neighbours that counts as a discontinuity, metres");
    v("dropout_fraction", dropout_fraction, "probability that any sample is lost");
  }
  void Check() const {
    CheckRange("lateral_sigma_px", lateral_sigma_px, 0, 5);
    CheckRange("axial_scale", axial_scale, 0, 100);
    CheckRange("disparity_subpixel", disparity_subpixel, 0, 1024);
    CheckPositive("baseline_m", baseline_m);
    CheckPositive("ir_focal_px", ir_focal_px);
    CheckRange("edge_dropout_px", edge_dropout_px, 0, 50);
    CheckPositive("edge_threshold_m", edge_threshold_m);
    CheckRange("dropout_fraction", dropout_fraction, 0, 1);
  }
};

class KinectNoise : public PerturbationWithOptions<KinectNoiseOptions> {
 public:
  static constexpr const char* kType = "kinect_noise";
  explicit KinectNoise(const Options& options);
  std::string_view name() const override { return kType; }
  void Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const override;

  // sigma_z of step 3 in metres, for depth z (metres) and surface angle theta (radians).
  static double AxialSigma(double z, double theta, bool angle_term);

 private:
  // theta^2 / (pi/2 - theta)^2 against cos(theta) in kAngleSteps steps (acos per pixel would
  // cost more than the rest of the model).
  static constexpr int kAngleSteps = 1024;
  float angle_term_[kAngleSteps + 2];
};

}  // namespace evalrun
