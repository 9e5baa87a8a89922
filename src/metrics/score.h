#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "config/check.h"
#include "geometry/pose.h"
#include "metrics/model_distance.h"

namespace evalrun {

// When a pose counts as a success: the right object and every enabled error at or under its
// bound. Defaults 5 degrees and 2 cm (issue 4), a criterion of the "n degrees, m cm" form of
// Shotton et al. (CVPR 2013, 5 degrees and 5 cm). The ADD criterion is Hinterstoisser et al.
// (ACCV 2012): ADD, or ADD-S for an object with a declared symmetry, at most a fraction
// of the diameter (0.1 there and in the LINEMOD literature since); 0 disables it.
struct SuccessThresholds {
  double max_rot_err_deg = 5.0;
  double max_trans_err_mm = 20.0;
  double max_add_diameter_fraction = 0.0;

  template <class V>
  void VisitFields(V& v) {
    v("max_rot_err_deg", max_rot_err_deg,
      "largest symmetry-aware rotation error of a successful pose, degrees");
    v("max_trans_err_mm", max_trans_err_mm,
      "largest symmetry-aware translation error of a successful pose, millimetres");
    v("max_add_diameter_fraction", max_add_diameter_fraction,
      "largest ADD(-S) of a successful pose as a fraction of the object diameter "
      "(0.1 in Hinterstoisser et al. 2012; 0: not tested)");
  }
  void Check() const {
    CheckRange("max_rot_err_deg", max_rot_err_deg, 0, 180);
    CheckRange("max_trans_err_mm", max_trans_err_mm, 0, 1e9);
    CheckRange("max_add_diameter_fraction", max_add_diameter_fraction, 0, 100);
  }
};

// The `metrics` block of an experiment config.
struct MetricsOptions {
  SuccessThresholds success;
  int top_k = 5;
  int max_model_points = 10000;
  bool truth_distance = false;

  template <class V>
  void VisitFields(V& v) {
    v("success", success, "when a pose estimate counts as a success");
    v("truth_distance", truth_distance,
      "also record each trial's descriptor distance to the nearest training view of the true "
      "object (trials.csv truth_distance; the VCSH paper's Fig. 11 plots it against lux); "
      "the nearest-neighbour distance, also for classifier rows; one more search per trial");
    v("top_k", top_k, "recognition is also reported as top-1 .. top-k rates");
    v("max_model_points", max_model_points,
      "model points for ADD / ADD-S (mesh vertices, evenly strided down to this many)");
  }
  void Check() const {
    CheckRange("top_k", top_k, 1, 1000);
    CheckRange("max_model_points", max_model_points, 1, 10000000);
  }
};

// The errors of one pose estimate against the truth; lower is better for all.
struct PoseErrors {
  double rot_err_deg = 0;   // RotationErrorDeg, symmetry-aware
  double trans_err_mm = 0;  // TranslationErrorMm, symmetry-aware
  double yaw_err_deg = 0;   // YawErrorDeg: the turn about the vertical only, symmetry-aware
  double add_mm = std::numeric_limits<double>::quiet_NaN();   // AddMm; NaN without points
  double adds_mm = std::numeric_limits<double>::quiet_NaN();  // AddSMm; NaN without points
  // ADD(-S): ADD-S for an object with a declared symmetry, ADD otherwise (Hinterstoisser et
  // al. 2012); what the ADD criterion tests.
  double add_or_adds_mm = std::numeric_limits<double>::quiet_NaN();
  // The BOP Challenge's errors as its thresholds take them (bop_toolkit
  // scripts/eval_calc_scores.py): MSSD over the object's diameter, and MSPD in pixels of an
  // image 640 px wide (MSPD x 640 / width). NaN without model points; MSPD also without a
  // camera (whole-object observations).
  double bop_mssd = std::numeric_limits<double>::quiet_NaN();
  double bop_mspd = std::numeric_limits<double>::quiet_NaN();
};

// Every error of PoseErrors for one estimate; ADD and ADD-S from one pass over the points.
// `camera` is the view's, for MSPD; null: no MSPD.
PoseErrors ScorePose(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                     const MetricModel& model, const Pinhole* camera = nullptr);

// Right object and errors within `thresholds`. With the ADD criterion enabled, a NaN ADD (a
// model without points) fails it: a criterion that cannot be tested is not passed.
bool PoseSucceeded(bool right_object, const PoseErrors& errors, double diameter_m,
                   const SuccessThresholds& thresholds);

// One trial's score: what trials.csv records and AggregateTrials consumes.
struct TrialScore {
  // The trial produced no prediction (descriptor returned nothing, ICP diverged ...): wrong and
  // pose-failed in the rates, absent from the error statistics.
  bool failed = false;
  int rank = 0;          // of the true object among the distinct predictions; 0: not among them
  bool correct = false;  // top-1: rank == 1
  std::optional<PoseErrors> errors;  // when a pose was estimated
  bool pose_ok = false;              // PoseSucceeded
  // The truth is an object instance (what BOP's recalls count): false for a capture that holds
  // none of the dataset's objects.
  bool instance = true;
};

// Scores a trial that produced `ranked_objects` (best first) and, optionally, a pose of the
// best-ranked object. `true_model` describes the true object; errors are measured in its frame
// even when the prediction is wrong (recorded, but not aggregated: see AggregateTrials).
TrialScore ScoreTrial(const std::string& true_object,
                      const std::vector<std::string>& ranked_objects,
                      const std::optional<Pose>& est_cam_from_model, const Pose& gt_cam_from_model,
                      const MetricModel& true_model, const SuccessThresholds& thresholds,
                      const Pinhole* camera = nullptr);

// The score of a trial that failed before predicting anything.
TrialScore FailedTrial();

}  // namespace evalrun
