#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/score.h"

namespace evalrun {

// One trial: one descriptor on one test view of one object under one condition. The row of
// trials.csv (DESIGN.md "Output of a run"); units are the reports' (degrees, millimetres).
struct TrialRow {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  int64_t trial = 0;  // the test case's index in the plan: rows sort by (trial, descriptor)
  std::string descriptor;
  std::vector<nlohmann::json> condition;  // one value per sweep axis
  std::string object;
  int view = 0;
  double view_azimuth_deg = 0, view_elevation_deg = 0, view_roll_deg = 0, view_distance_m = 0;
  size_t points = 0;  // object points after preprocessing
  std::string predicted_object;
  int rank = 0;  // of the true object among the ranked predictions (0: not among them)
  bool correct = false;
  // Nearest neighbour: the distance of the best match (lower is better). With a classifier
  // (matcher.classifier lsm or svm): the classifier's score of the predicted object (higher is
  // better: LSM's |P^T z| / |z| in [0, 1], SVM's votes plus a tie-breaker below 0.5).
  double match_distance = kNaN;
  // metrics.truth_distance: the distance to the true object's nearest training view (lower is
  // better; the VCSH paper's Fig. 11), NaN otherwise.
  double truth_distance = kNaN;
  // Pose errors of the predicted pose against the truth, measured in the true object's frame
  // (NaN without a pose); lower is better.
  double rot_err_deg = kNaN, trans_err_mm = kNaN, add_mm = kNaN, adds_mm = kNaN;
  double yaw_err_deg = kNaN;  // the turn about the model's vertical (z) only
  bool pose_ok = false;
  double inlier_fraction = kNaN;  // verification score
  // Render-and-compare verification (verify.render_compare): the score in [0, 1], higher is
  // better (NaN when not run).
  double render_score = kNaN;
  int icp_iterations = 0;
  // Yaw estimation (CCH, Ekvall et al. 2003): C = (mu_max - mu_avg) / (mu_2nd - mu_avg) of the
  // yaw vote, higher is more certain; NaN for other pipelines.
  double yaw_confidence = kNaN;
  // Localisation in the image (CCH's window search, the paper's Table I); loc -1 = not run.
  // loc: a candidate window holds >= 40 % of the object; winnr: the rank of the first such
  // window (0: none); winsz: its area / the image's; integrity ("INT"): the object's share
  // inside it. Higher loc and integrity are better, lower winnr and winsz.
  int loc = -1;
  int winnr = 0;
  double winsz = kNaN, integrity = kNaN;
  // Whole-object observations (sampler surface): t_render_ms is the time to sample the
  // surface and t_preprocess_ms 0. With a classifier t_match_ms is its ranking and t_pose_ms
  // includes the nearest-neighbour search for the predicted object's nearest training view.
  double t_render_ms = 0, t_preprocess_ms = 0, t_feature_ms = 0, t_match_ms = 0, t_pose_ms = 0;
  // Scenes (config `scenes`): the cluster the row describes (-1: the whole image, or not a
  // scene), and in a detection row (below) every cluster's own answer.
  int cluster = -1;
  // ICP fitness at the returned pose: RMS distance of the matched points, millimetres (lower
  // is better; NaN without ICP).
  double icp_rmse_mm = kNaN;
  // The estimated cam_from_model: R row-major (9) then t in metres (3); empty without a pose.
  std::vector<double> est_pose;
  // A scene's per-cluster answer (detections.csv), not a trial: the scene's trial row is the
  // cluster each pipeline takes for the scene's object.
  bool detection = false;
  // "ok"; "failed" (no prediction: empty view, descriptor error); "rejected" (verification
  // withdrew the prediction); "refine_failed" (ICP failed; the initial pose is scored);
  // scenes: "not_found" (no cluster recognised as the scene's object), "unscored" (a scene
  // without ground truth: its best verified detection, left out of the rates).
  std::string status = "ok";
  std::string message;

  // What the aggregation counts (AggregateTrials).
  TrialScore Score() const;

  // est_pose from and back to a pose. The way back re-orthonormalises the rotation (the numbers
  // may have gone through text); nullopt when the row has no pose.
  void SetEstimatedPose(const Pose& cam_from_model);
  std::optional<Pose> EstimatedPose() const;

  // Lossless JSON form (the journal's): doubles round-trip, NaN as null.
  nlohmann::json ToJson() const;
  static TrialRow FromJson(const nlohmann::json& j);  // throws nlohmann::json::exception
};

// What training one descriptor took (summary.json "train").
struct TrainInfo {
  size_t views = 0;         // training views described into the database
  size_t failed_views = 0;  // training views the descriptor could not describe
  size_t entries = 0;       // database rows (OUR-CVFH: several per view)
  double seconds = 0;       // render + preprocess + describe, wall time; from the cache's record
  // Training the row's classifier (matcher.classifier lsm/svm) on the database, wall time; 0
  // for nearest neighbour. Not cached: classifiers are trained on every run.
  double classifier_seconds = 0;
  bool from_cache = false;
  std::string cache_file;
};

}  // namespace evalrun
