#pragma once

// Pose refinement by ICP against a PoseModel: none, point-to-point ICP (Besl and McKay, PAMI
// 1992; closed-form step by Kabsch/Umeyama) or point-to-plane ICP (Chen and Medioni, IVC 1992;
// linear least-squares step as in Low, UNC TR04-004, 2004). These are the algorithms of PCL's
// IterativeClosestPoint and IterativeClosestPointWithNormals, written here rather than called:
// PCL rebuilds a kd-tree over its target for every call (we index each model once and share
// it across threads), checks no wall-clock budget, and its correspondence estimation is not
// documented as safe for concurrent use on shared data.

#include <cstddef>
#include <string>

#include "config/fields.h"
#include "geometry/pose.h"
#include "pose/pose_model.h"
#include "preprocess/point_set.h"

namespace evalrun {

enum class RefineMethod { kNone, kIcp, kPointToPlane };

// The "refine" block of the "pose" config.
struct RefineOptions {
  RefineMethod method = RefineMethod::kPointToPlane;
  double max_correspondence_mm = 15;
  int max_iterations = 30;
  double max_time_ms = 0;  // none: a result must not depend on how busy the machine is
  int max_points = 1000;
  double convergence_mm = 0.01;
  int min_correspondences = 10;

  template <class V>
  void VisitFields(V& v) {
    v("method", method, "pose refinement: none, point-to-point ICP or point-to-plane ICP",
      {{"none", RefineMethod::kNone},
       {"icp", RefineMethod::kIcp},
       {"point_to_plane", RefineMethod::kPointToPlane}});
    v("max_correspondence_mm", max_correspondence_mm,
      "observed points farther than this from the posed model are left out of a step");
    v("max_iterations", max_iterations, "ICP steps at most");
    v("max_time_ms", max_time_ms,
      "wall-clock cap per refinement, 0 = none (the default: max_iterations bounds the work); "
      "past a cap the current estimate is kept, so a binding cap makes results depend on the "
      "machine's speed and load, and manifest.json lists it under wall_clock_caps");
    v("max_points", max_points, "observed points used (an evenly strided subsample)");
    v("convergence_mm", convergence_mm,
      "stop when a step moves every matched point less than this");
    v("min_correspondences", min_correspondences,
      "fewer matched points than this in any step is a failure (ok = false)");
  }
  void Check() const;
};

struct RefineResult {
  Pose cam_from_model;  // the refined pose; the initial one when !ok
  bool ok = false;
  // The last step moved no matched point by convergence_mm; false after max_iterations or the
  // time cap (the pose is still usable: ok says that), and for kNone.
  bool converged = false;
  int iterations = 0;
  // At the returned pose, over the points used: RMS distance of the matched points to their
  // nearest model points (NaN with no match), and how many matched.
  double rmse_mm = 0;
  size_t correspondences = 0;
  std::string message;  // why !ok, or a note (time cap reached); empty otherwise
};

// Refines `initial_cam_from_model` so the model surface fits `observed` (camera frame): the
// observed points are taken into the model frame and aligned to the fixed model points, so the
// model's index serves every call. Deterministic and thread-safe (no shared mutable state); the
// only input that can change a result between calls is the time cap. A failure (no observed
// points, too few correspondences, a degenerate step) returns ok = false with a message and
// the initial pose; it never throws on data. kNone returns the initial pose with its fit.
RefineResult RefinePose(const PointSet& observed, const PoseModel& model,
                        const Pose& initial_cam_from_model, const RefineOptions& options);

}  // namespace evalrun
