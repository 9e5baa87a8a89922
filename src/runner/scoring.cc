#include "runner/scoring.h"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

namespace evalrun {

TrialRow ScoreOutcome(TrialRow row, const TrialOutcome& outcome, const GroundTruth& truth,
                      const RenderedView* view, const Catalog& catalog, const ObjectModels& models,
                      const SuccessThresholds& thresholds) {
  std::vector<std::string> ranked;
  for (const Hypothesis& hypothesis : outcome.hypotheses)
    ranked.push_back(catalog.objects[hypothesis.object].id);
  if (!ranked.empty()) {
    row.predicted_object = ranked.front();
    row.match_distance = outcome.hypotheses.front().score;
  }
  row.truth_distance = outcome.truth_distance;
  row.inlier_fraction = outcome.inlier_fraction;
  row.render_score = outcome.render_score;
  row.icp_iterations = outcome.icp_iterations;
  row.icp_rmse_mm = outcome.icp_rmse_mm;
  row.yaw_confidence = outcome.image.yaw_confidence;
  row.loc = outcome.image.loc;
  row.winnr = outcome.image.winnr;
  row.winsz = outcome.image.winsz;
  row.integrity = outcome.image.integrity;
  row.t_feature_ms = outcome.feature_ms;
  row.t_match_ms = outcome.match_ms;
  row.t_pose_ms = outcome.pose_ms;
  if (outcome.cam_from_model) row.SetEstimatedPose(*outcome.cam_from_model);
  row.status = outcome.status;
  row.message = outcome.message;
  const bool stands =
      outcome.status == TrialStatus::kOk || outcome.status == TrialStatus::kRefineFailed;
  if (truth.absent && outcome.status != TrialStatus::kFailed) return ScoreAbsence(row, stands);
  if (!stands || truth.object == TrialInput::kNoObject) return row;
  const std::string& truth_id = catalog.objects[truth.object].id;
  if (!truth.cam_from_model) {
    const auto found = std::find(ranked.begin(), ranked.end(), truth_id);
    row.rank = found == ranked.end() ? 0 : static_cast<int>(found - ranked.begin()) + 1;
    row.correct = row.rank == 1;
    return row;
  }
  std::optional<Pinhole> camera;
  if (view != nullptr)
    camera = Pinhole{view->intrinsics.fx, view->intrinsics.fy, view->intrinsics.cx,
                     view->intrinsics.cy, view->intrinsics.width};
  const TrialScore score =
      ScoreTrial(truth_id, ranked, outcome.cam_from_model, *truth.cam_from_model,
                 models.metric[truth.object], thresholds, camera ? &*camera : nullptr);
  row.rank = score.rank;
  row.correct = score.correct;
  row.pose_ok = score.pose_ok;
  if (score.errors) {
    row.rot_err_deg = score.errors->rot_err_deg;
    row.trans_err_mm = score.errors->trans_err_mm;
    row.yaw_err_deg = score.errors->yaw_err_deg;
    row.add_mm = score.errors->add_mm;
    row.adds_mm = score.errors->adds_mm;
    row.bop_mssd = score.errors->bop_mssd;
    row.bop_mspd = score.errors->bop_mspd;
  }
  return row;
}

TrialRow ScoreAbsence(TrialRow row, bool detected) {
  row.rot_err_deg = row.trans_err_mm = row.add_mm = row.adds_mm = row.yaw_err_deg = TrialRow::kNaN;
  row.bop_mssd = row.bop_mspd = TrialRow::kNaN;
  if (detected) {
    // A scene's best detection comes unscored (SelectSceneRow); here it is scored, as wrong.
    if (row.status == TrialStatus::kUnscored) row.status = TrialStatus::kOk;
    row.rank = 0;
    row.correct = false;
    row.pose_ok = false;
    row.message =
        fmt::format("false positive: {} detected in a scene without the dataset's objects",
                    row.predicted_object);
    return row;
  }
  // A withdrawn detection is no answer: it stays in the message only.
  std::string said = row.message;
  if (!row.predicted_object.empty())
    said = fmt::format("{} withdrawn{}{}", row.predicted_object, said.empty() ? "" : ": ", said);
  row.predicted_object.clear();
  row.est_pose.clear();
  row.rank = 1;
  row.correct = true;
  row.pose_ok = true;
  row.message = "not here: right, the scene holds none of the dataset's objects" +
                (said.empty() ? std::string() : " (" + said + ")");
  row.status = TrialStatus::kNotFound;
  return row;
}

}  // namespace evalrun
