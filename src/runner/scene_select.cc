#include "runner/scene_select.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "runner/scene_source.h"
#include "runner/scoring.h"

namespace evalrun {
namespace {

bool Answered(const TrialRow& row) {
  return row.status == TrialStatus::kOk || row.status == TrialStatus::kRefineFailed;
}

double InlierKey(const TrialRow& row) {
  return std::isnan(row.inlier_fraction) ? -1.0 : row.inlier_fraction;
}

// The scene's own columns over a cluster's answer.
TrialRow Answer(const TrialRow& cluster_row, const TrialRow& scene_row, int cluster) {
  TrialRow row = cluster_row;
  row.trial = scene_row.trial;
  row.condition = scene_row.condition;
  row.object = scene_row.object;
  row.view = scene_row.view;
  row.view_azimuth_deg = scene_row.view_azimuth_deg;
  row.view_elevation_deg = scene_row.view_elevation_deg;
  row.view_roll_deg = scene_row.view_roll_deg;
  row.view_distance_m = scene_row.view_distance_m;
  row.t_render_ms = scene_row.t_render_ms;
  row.t_preprocess_ms = scene_row.t_preprocess_ms;
  row.cluster = cluster;
  row.detection = false;
  return row;
}

}  // namespace

TrialRow SelectSceneRow(const std::vector<TrialRow>& cluster_rows, const std::string& scene_object,
                        int truth_cluster, const TrialRow& scene_row) {
  // Without the dataset's objects, the best verified detection of any object is the answer,
  // and a false positive.
  const bool absent = scene_object == kNoObjectInScene;
  const std::string truth_object = absent ? "" : scene_object;
  int best = -1;
  bool any_rejected = false;
  for (size_t k = 0; k < cluster_rows.size(); ++k) {
    const TrialRow& row = cluster_rows[k];
    const bool candidate = truth_object.empty() || row.predicted_object == truth_object;
    if (!candidate) continue;
    if (!Answered(row)) {
      any_rejected |= row.status == TrialStatus::kRejected;
      continue;
    }
    // Clusters come largest first: ties go to the larger one.
    if (best < 0 || InlierKey(row) > InlierKey(cluster_rows[static_cast<size_t>(best)])) {
      best = static_cast<int>(k);
    }
  }
  // Every pipeline's time over the whole scene: the clusters are described one after another.
  double feature = 0, match = 0, pose = 0;
  for (const TrialRow& row : cluster_rows) {
    feature += row.t_feature_ms;
    match += row.t_match_ms;
    pose += row.t_pose_ms;
  }
  TrialRow row;
  if (best >= 0) {
    row = Answer(cluster_rows[static_cast<size_t>(best)], scene_row, best);
    if (truth_object.empty()) {
      row.status = TrialStatus::kUnscored;
      row.correct = false;
      row.pose_ok = false;
    } else if (truth_cluster >= 0 && best != truth_cluster) {
      row.correct = false;
      row.pose_ok = false;
      row.message = fmt::format("recognised {} in cluster {}, but the object is cluster {}",
                                truth_object, best, truth_cluster);
    }
  } else {
    // The object's own cluster (when known) says how far from recognised it was.
    const bool known = truth_cluster >= 0 && truth_cluster < static_cast<int>(cluster_rows.size());
    row = known ? Answer(cluster_rows[static_cast<size_t>(truth_cluster)], scene_row, -1)
                : Answer(TrialRow{}, scene_row, -1);
    row.descriptor = cluster_rows.empty() ? scene_row.descriptor : cluster_rows.front().descriptor;
    row.correct = false;
    row.pose_ok = false;
    std::string predictions;
    for (size_t k = 0; k < cluster_rows.size(); ++k)
      predictions += fmt::format("{}{}: {}", k == 0 ? "" : ", ", k,
                                 cluster_rows[k].predicted_object.empty()
                                     ? std::string(StatusName(cluster_rows[k].status))
                                     : cluster_rows[k].predicted_object);
    const bool all_failed =
        !cluster_rows.empty() &&
        std::all_of(cluster_rows.begin(), cluster_rows.end(), [&](const TrialRow& r) {
          return r.status == TrialStatus::kFailed && r.message == cluster_rows.front().message;
        });
    if (cluster_rows.empty()) {
      row.status = TrialStatus::kNotFound;
      row.message = "no cluster left after plane removal and clustering";
    } else if (all_failed) {
      // One reason for every cluster (no colour, say) is the scene's reason.
      row.status = TrialStatus::kFailed;
      row.message = "every cluster: " + cluster_rows.front().message;
    } else if (truth_object.empty()) {
      row.status = TrialStatus::kUnscored;
      row.message = "no verified detection (clusters " + predictions + ")";
    } else {
      row.status = any_rejected ? TrialStatus::kRejected : TrialStatus::kNotFound;
      row.message =
          fmt::format("no cluster {} as {} (clusters {})", any_rejected ? "verified" : "recognised",
                      truth_object, predictions);
    }
  }
  row.t_feature_ms = feature;
  row.t_match_ms = match;
  row.t_pose_ms = pose;
  if (absent && row.status != TrialStatus::kFailed) row = ScoreAbsence(row, best >= 0);
  return row;
}

}  // namespace evalrun
