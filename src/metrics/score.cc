#include "metrics/score.h"

#include "metrics/pose_error.h"
#include "metrics/recognition.h"

namespace evalrun {

PoseErrors ScorePose(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                     const MetricModel& model, const Pinhole* camera) {
  PoseErrors errors;
  errors.rot_err_deg = RotationErrorDeg(est_cam_from_model, gt_cam_from_model, model.symmetry());
  errors.trans_err_mm = TranslationErrorMm(est_cam_from_model, gt_cam_from_model, model.symmetry());
  errors.yaw_err_deg = YawErrorDeg(est_cam_from_model, gt_cam_from_model, model.symmetry());
  if (model.has_points()) {
    const AddResult add = AddAndAddSMm(est_cam_from_model, gt_cam_from_model, model.index());
    errors.add_mm = add.add_mm;
    errors.adds_mm = add.adds_mm;
    errors.add_or_adds_mm =
        model.symmetry().kind == Symmetry::Kind::kNone ? add.add_mm : add.adds_mm;
    if (model.diameter_m() > 0)
      errors.bop_mssd =
          MssdMm(est_cam_from_model, gt_cam_from_model, model) / (1000.0 * model.diameter_m());
    if (camera != nullptr && camera->width > 0)
      errors.bop_mspd =
          MspdPx(est_cam_from_model, gt_cam_from_model, model, *camera) * 640.0 / camera->width;
  }
  return errors;
}

bool PoseSucceeded(bool right_object, const PoseErrors& errors, double diameter_m,
                   const SuccessThresholds& thresholds) {
  if (!right_object) return false;
  if (!(errors.rot_err_deg <= thresholds.max_rot_err_deg)) return false;
  if (!(errors.trans_err_mm <= thresholds.max_trans_err_mm)) return false;
  if (thresholds.max_add_diameter_fraction > 0 &&
      !(errors.add_or_adds_mm <= thresholds.max_add_diameter_fraction * diameter_m * 1000.0))
    return false;
  return true;
}

TrialScore ScoreTrial(const std::string& true_object,
                      const std::vector<std::string>& ranked_objects,
                      const std::optional<Pose>& est_cam_from_model, const Pose& gt_cam_from_model,
                      const MetricModel& true_model, const SuccessThresholds& thresholds,
                      const Pinhole* camera) {
  TrialScore score;
  score.rank = RankOfTruth(ranked_objects, true_object);
  score.correct = score.rank == 1;
  if (est_cam_from_model) {
    score.errors = ScorePose(*est_cam_from_model, gt_cam_from_model, true_model, camera);
    score.pose_ok =
        PoseSucceeded(score.correct, *score.errors, true_model.diameter_m(), thresholds);
  }
  return score;
}

TrialScore FailedTrial() {
  TrialScore score;
  score.failed = true;
  return score;
}

}  // namespace evalrun
