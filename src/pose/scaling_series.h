#pragma once

// 6-D pose by sampling from a geometric measurement model with the Scaling Series algorithm
// (Petrovskaya and Thrun; used for textureless objects by Schwarz/Stückler et al., "Localization
// and pose estimation of textureless objects for autonomous exploration missions", sections
// 3.1-3.2): start from a rough position with unknown orientation, and anneal the surface width
// epsilon of the inlier-fraction likelihood while the sampling neighbourhoods shrink.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "config/fields.h"
#include "geometry/pose.h"
#include "pose/distance_field.h"

namespace evalrun {

// The "scaling_series" block of the "pose" config.
struct ScalingSeriesOptions {
  // The paper's schedules: battery (20 x 4 x 10 cm) 10 cm -> 3 cm in 16 iterations, cup
  // (radius 8 cm) 8 cm -> 3 cm in 12. Both start at half the object's largest extent ("the
  // entire inner volume is occupied by the surface boundary"): 0 selects that per object.
  double initial_epsilon_mm = 0;
  double final_epsilon_mm = 30;
  // 0: round(13.3 * ln(initial / final)), which gives the battery's 16 (and 13 for the cup).
  int iterations = 0;
  // Radius of the initial position uncertainty around the rough position, mm; 0: the object's
  // bounding radius. Orientation starts unknown (all of SO(3)).
  double position_radius_mm = 0;
  int particles = 1500;           // samples weighed per iteration, at most
  int samples_per_particle = 15;  // M: new samples around each survivor of the pruning
  int points = 120;               // observed points the likelihood looks at (evenly strided)
  double likelihood_mean = 1.0;   // mu of exp(-(r - mu)^2 / 2 sigma^2), r the inlier fraction
  double likelihood_sigma = 0.1;  // sigma of the same
  double field_cell_mm = 4;       // DistanceField cell
  // Distinct high-ranked particles returned for ICP. The paper refines the best one; at the
  // final 3 cm width several poses tie and the best can sit in a wrong ICP basin (1 battery
  // view in 12 of tests/runner), so the caller refines each mode and keeps the best fit.
  int modes = 3;

  template <class V>
  void VisitFields(V& v) {
    v("initial_epsilon_mm", initial_epsilon_mm,
      "surface width of the first iteration, mm (0: half the object's largest extent, as the "
      "paper's battery and cup schedules)");
    v("final_epsilon_mm", final_epsilon_mm, "surface width of the last iteration, mm");
    v("iterations", iterations,
      "annealing iterations (0: round(13.3 ln(initial/final)), 16 for the paper's battery)");
    v("position_radius_mm", position_radius_mm,
      "initial position uncertainty around the foreground centroid, mm (0: the object's "
      "bounding radius)");
    v("particles", particles, "particles weighed per iteration, at most");
    v("samples_per_particle", samples_per_particle,
      "new samples drawn in the neighbourhood of each particle that survives pruning");
    v("points", points, "observed points the likelihood evaluates (an evenly strided subset)");
    v("likelihood_mean", likelihood_mean, "mu of the inlier-fraction likelihood (section 3.1)");
    v("likelihood_sigma", likelihood_sigma,
      "sigma of the inlier-fraction likelihood (section 3.1)");
    v("field_cell_mm", field_cell_mm,
      "cell of the precomputed distance-to-surface grid, mm (trilinear between nodes)");
    v("modes", modes,
      "distinct best particles refined by ICP, the best fit kept (1: the paper's best particle "
      "only)");
  }
  void Check() const;
};

struct ScalingSeriesSchedule {
  std::vector<double> epsilon;  // metres, per iteration, decreasing
  double position_radius = 0;   // metres, initial
};

// The schedule `options` give for the object of `field`.
ScalingSeriesSchedule MakeSchedule(const ScalingSeriesOptions& options, const DistanceField& field);

struct ScalingSeriesResult {
  Pose cam_from_model;  // the highest-ranked particle, modes[0]
  // Up to options.modes particles, best first, each at least 15 degrees or 15 mm from the
  // others.
  std::vector<Pose> modes;
  bool ok = false;             // false: no observed points
  double inlier_fraction = 0;  // of the returned pose at the final epsilon
  int iterations = 0;
  size_t evaluations = 0;  // likelihood evaluations (particles weighed)
};

// Searches the pose of the model whose distance field is `field` that best explains the
// observed points `observed_cam` (camera frame, metres), with unknown orientation and the
// rough position from `foreground_centroid_cam`: the centroid of a visible surface lies in
// front of the object's centre, so the search centre is pushed back along the viewing ray by
// half the bounding radius (the offset of a sphere's visible-cap centroid) and the initial
// position ball covers the rest. Deterministic for a seed; thread-safe.
ScalingSeriesResult EstimateScalingSeries(const std::vector<Eigen::Vector3f>& observed_cam,
                                          const Eigen::Vector3f& foreground_centroid_cam,
                                          const DistanceField& field,
                                          const ScalingSeriesOptions& options, uint64_t seed);

// The inlier fraction r_epsilon (section 3.1): the share of `observed_cam` within `epsilon`
// (metres) of the surface of the model placed at cam_from_model. Unitless, higher is better.
double InlierFraction(const std::vector<Eigen::Vector3f>& observed_cam, const DistanceField& field,
                      const Pose& cam_from_model, double epsilon);

}  // namespace evalrun
