#include "report/bop_export.h"

#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "report/bop.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {

std::vector<std::string> WriteBopResults(const std::string& folder, const Experiment& experiment,
                                         const Catalog& catalog,
                                         const std::vector<TrialRow>& rows) {
  std::map<std::string, int> bop_id;
  for (size_t o = 0; o < catalog.objects.size(); ++o)
    bop_id[catalog.objects[o].id] =
        catalog.objects[o].bop_obj_id > 0 ? catalog.objects[o].bop_obj_id : static_cast<int>(o) + 1;
  const std::vector<std::vector<nlohmann::json>> conditions =
      SweepConditions(experiment.options.sweep);
  std::map<std::vector<nlohmann::json>, int> condition_index;
  for (size_t c = 0; c < conditions.size(); ++c)
    condition_index[conditions[c]] = static_cast<int>(c);
  const bool scenes = !experiment.options.scenes.files.empty();

  std::vector<std::string> written;
  for (const DescriptorEntry& entry : experiment.descriptors) {
    std::vector<BopEstimate> estimates;
    for (const TrialRow& row : rows) {
      const std::optional<Pose> pose = row.EstimatedPose();
      if (row.detection || row.descriptor != entry.label || !pose) continue;
      if (row.status != TrialStatus::kOk && row.status != TrialStatus::kRefineFailed &&
          row.status != TrialStatus::kUnscored)
        continue;
      const auto object = bop_id.find(row.predicted_object);
      const auto condition = condition_index.find(row.condition);
      if (object == bop_id.end() || condition == condition_index.end()) continue;
      BopEstimate estimate;
      estimate.scene_id = condition->second;
      estimate.im_id = scenes ? row.view : static_cast<int>(row.trial);
      estimate.obj_id = object->second;
      estimate.score = std::isnan(row.inlier_fraction) ? 1.0 : row.inlier_fraction;
      estimate.cam_from_model = *pose;  // re-orthonormalised: the writer checks the rotation
      estimate.time_s = (row.t_feature_ms + row.t_match_ms + row.t_pose_ms) / 1000.0;
      estimates.push_back(estimate);
    }
    if (estimates.empty()) continue;
    SumTimesPerImage(&estimates);  // BOP wants one time per image
    std::error_code ec;
    std::filesystem::create_directories(folder + "/bop", ec);
    const std::string path = PathInside(
        folder, fmt::format("bop/evalrun-{}_{}-test.csv", entry.label, experiment.options.name));
    WriteBopCsv(path, estimates);
    written.push_back(path);
  }
  return written;
}

}  // namespace evalrun
