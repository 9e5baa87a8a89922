#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/score.h"

namespace evalrun {

// What became of a trial. Only kOk and kRefineFailed rows are scored.
enum class TrialStatus {
  kOk,
  kFailed,        // no prediction: an empty view, a descriptor error
  kRejected,      // verification withdrew the prediction
  kRefineFailed,  // ICP failed; the initial pose is scored
  kNotFound,      // a scene: no cluster recognised as the scene's object
  kUnscored,      // a scene without ground truth: its best verified detection, not in the rates
};

// trials.csv's names: "ok", "failed", "rejected", "refine_failed", "not_found", "unscored".
std::string_view StatusName(TrialStatus status);
std::optional<TrialStatus> ParseStatus(std::string_view name);
inline std::ostream& operator<<(std::ostream& out, TrialStatus status) {
  return out << StatusName(status);
}

// One trial: one pipeline on one test view of one object under one condition. The row of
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
  // The BOP Challenge's MSSD over the diameter and MSPD in px of a 640-px-wide image
  // (PoseErrors::bop_mssd, bop_mspd), NaN without a pose.
  double bop_mssd = kNaN, bop_mspd = kNaN;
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
  TrialStatus status = TrialStatus::kOk;
  std::string message;
  // Named values beyond the fixed columns, one trials.csv column each (after message, sorted
  // by name; empty where a row has none): what the perturbations achieved
  // ("achieved.occlusion.fraction", PerturbationRecord's keys under "achieved.": not
  // "perturb.", which names the swept options, e.g. depth_noise's sigma_mm set and achieved).
  std::map<std::string, double> extras;

  // Every column of `row` (a TrialRow, const or not) in trials.csv order, as v(name, field)
  // (v.Condition(condition) for the sweep's columns, v.Extras(extras) for the named ones);
  // `detection` is v.JsonOnly: trials.csv and detections.csv are split by it. The CSV writer,
  // the parser that merge and report use and the journal's JSON all go through this one list:
  // a new column is one line here.
  template <class Row, class V>
  static void VisitColumns(Row& row, V& v) {
    v("trial", row.trial);
    v("descriptor", row.descriptor);
    v.Condition(row.condition);
    v("object", row.object);
    v("view", row.view);
    v("view_azimuth_deg", row.view_azimuth_deg);
    v("view_elevation_deg", row.view_elevation_deg);
    v("view_roll_deg", row.view_roll_deg);
    v("view_distance_m", row.view_distance_m);
    v("points", row.points);
    v("predicted_object", row.predicted_object);
    v("rank", row.rank);
    v("correct", row.correct);
    v("match_distance", row.match_distance);
    v("truth_distance", row.truth_distance);
    v("rot_err_deg", row.rot_err_deg);
    v("trans_err_mm", row.trans_err_mm);
    v("add_mm", row.add_mm);
    v("adds_mm", row.adds_mm);
    v("yaw_err_deg", row.yaw_err_deg);
    v("bop_mssd", row.bop_mssd);
    v("bop_mspd", row.bop_mspd);
    v("pose_ok", row.pose_ok);
    v("inlier_fraction", row.inlier_fraction);
    v("render_score", row.render_score);
    v("icp_iterations", row.icp_iterations);
    v("yaw_confidence", row.yaw_confidence);
    v("loc", row.loc);
    v("winnr", row.winnr);
    v("winsz", row.winsz);
    v("int", row.integrity);
    v("t_render_ms", row.t_render_ms);
    v("t_preprocess_ms", row.t_preprocess_ms);
    v("t_feature_ms", row.t_feature_ms);
    v("t_match_ms", row.t_match_ms);
    v("t_pose_ms", row.t_pose_ms);
    v("cluster", row.cluster);
    v("icp_rmse_mm", row.icp_rmse_mm);
    v("est_pose", row.est_pose);
    v.JsonOnly("detection", row.detection);
    v("status", row.status);
    v("message", row.message);
    v.Extras(row.extras);
  }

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
