#include "runner/results.h"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/SVD>

namespace evalrun {

TrialScore TrialRow::Score() const {
  if (status == "failed" || status == "rejected") return FailedTrial();
  TrialScore score;
  score.rank = rank;
  score.correct = correct;
  score.pose_ok = pose_ok;
  if (!std::isnan(rot_err_deg)) {
    PoseErrors errors;
    errors.rot_err_deg = rot_err_deg;
    errors.trans_err_mm = trans_err_mm;
    errors.yaw_err_deg = yaw_err_deg;
    errors.add_mm = add_mm;
    errors.adds_mm = adds_mm;
    score.errors = errors;
  }
  return score;
}

void TrialRow::SetEstimatedPose(const Pose& cam_from_model) {
  est_pose.clear();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) est_pose.push_back(cam_from_model.rotation(r, c));
  for (int r = 0; r < 3; ++r) est_pose.push_back(cam_from_model.translation(r));
}

std::optional<Pose> TrialRow::EstimatedPose() const {
  if (est_pose.size() != 12) return std::nullopt;
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = est_pose[static_cast<size_t>(i)];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Pose(svd.matrixU() * svd.matrixV().transpose(),
              Eigen::Vector3d(est_pose[9], est_pose[10], est_pose[11]));
}

namespace {

// JSON has no NaN or infinity: NaN is null, infinities are the strings "inf" and "-inf" (the
// yaw vote's confidence is infinite when the vote has one mode).
nlohmann::json Number(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

double NumberFrom(const nlohmann::json& j) {
  if (j.is_null()) return TrialRow::kNaN;
  if (j.is_string()) {
    const std::string text = j.get<std::string>();
    if (text == "inf") return std::numeric_limits<double>::infinity();
    if (text == "-inf") return -std::numeric_limits<double>::infinity();
    throw nlohmann::json::type_error::create(302, "expected a number, found \"" + text + "\"", &j);
  }
  return j.get<double>();
}

}  // namespace

nlohmann::json TrialRow::ToJson() const {
  return nlohmann::json{{"trial", trial},
                        {"descriptor", descriptor},
                        {"condition", condition},
                        {"object", object},
                        {"view", view},
                        {"view_azimuth_deg", view_azimuth_deg},
                        {"view_elevation_deg", view_elevation_deg},
                        {"view_roll_deg", view_roll_deg},
                        {"view_distance_m", view_distance_m},
                        {"points", points},
                        {"predicted_object", predicted_object},
                        {"rank", rank},
                        {"correct", correct},
                        {"match_distance", Number(match_distance)},
                        {"truth_distance", Number(truth_distance)},
                        {"rot_err_deg", Number(rot_err_deg)},
                        {"trans_err_mm", Number(trans_err_mm)},
                        {"add_mm", Number(add_mm)},
                        {"adds_mm", Number(adds_mm)},
                        {"yaw_err_deg", Number(yaw_err_deg)},
                        {"pose_ok", pose_ok},
                        {"inlier_fraction", Number(inlier_fraction)},
                        {"render_score", Number(render_score)},
                        {"icp_iterations", icp_iterations},
                        {"yaw_confidence", Number(yaw_confidence)},
                        {"loc", loc},
                        {"winnr", winnr},
                        {"winsz", Number(winsz)},
                        {"int", Number(integrity)},
                        {"t_render_ms", t_render_ms},
                        {"t_preprocess_ms", t_preprocess_ms},
                        {"t_feature_ms", t_feature_ms},
                        {"t_match_ms", t_match_ms},
                        {"t_pose_ms", t_pose_ms},
                        {"cluster", cluster},
                        {"icp_rmse_mm", Number(icp_rmse_mm)},
                        {"est_pose", est_pose},
                        {"detection", detection},
                        {"status", status},
                        {"message", message}};
}

TrialRow TrialRow::FromJson(const nlohmann::json& j) {
  TrialRow row;
  row.trial = j.at("trial").get<int64_t>();
  row.descriptor = j.at("descriptor").get<std::string>();
  row.condition = j.at("condition").get<std::vector<nlohmann::json>>();
  row.object = j.at("object").get<std::string>();
  row.view = j.at("view").get<int>();
  row.view_azimuth_deg = j.at("view_azimuth_deg").get<double>();
  row.view_elevation_deg = j.at("view_elevation_deg").get<double>();
  row.view_roll_deg = j.at("view_roll_deg").get<double>();
  row.view_distance_m = j.at("view_distance_m").get<double>();
  row.points = j.at("points").get<size_t>();
  row.predicted_object = j.at("predicted_object").get<std::string>();
  row.rank = j.at("rank").get<int>();
  row.correct = j.at("correct").get<bool>();
  row.match_distance = NumberFrom(j.at("match_distance"));
  row.truth_distance = NumberFrom(j.at("truth_distance"));
  row.rot_err_deg = NumberFrom(j.at("rot_err_deg"));
  row.trans_err_mm = NumberFrom(j.at("trans_err_mm"));
  row.add_mm = NumberFrom(j.at("add_mm"));
  row.adds_mm = NumberFrom(j.at("adds_mm"));
  row.yaw_err_deg = NumberFrom(j.at("yaw_err_deg"));
  row.pose_ok = j.at("pose_ok").get<bool>();
  row.inlier_fraction = NumberFrom(j.at("inlier_fraction"));
  row.render_score = NumberFrom(j.at("render_score"));
  row.icp_iterations = j.at("icp_iterations").get<int>();
  row.yaw_confidence = NumberFrom(j.at("yaw_confidence"));
  row.loc = j.at("loc").get<int>();
  row.winnr = j.at("winnr").get<int>();
  row.winsz = NumberFrom(j.at("winsz"));
  row.integrity = NumberFrom(j.at("int"));
  row.t_render_ms = j.at("t_render_ms").get<double>();
  row.t_preprocess_ms = j.at("t_preprocess_ms").get<double>();
  row.t_feature_ms = j.at("t_feature_ms").get<double>();
  row.t_match_ms = j.at("t_match_ms").get<double>();
  row.t_pose_ms = j.at("t_pose_ms").get<double>();
  row.cluster = j.at("cluster").get<int>();
  row.icp_rmse_mm = NumberFrom(j.at("icp_rmse_mm"));
  row.est_pose = j.at("est_pose").get<std::vector<double>>();
  row.detection = j.at("detection").get<bool>();
  row.status = j.at("status").get<std::string>();
  row.message = j.at("message").get<std::string>();
  return row;
}

}  // namespace evalrun
