#include "report/scene_pictures.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "report/pose_overlay.h"
#include "runner/scene_source.h"
#include "util/error.h"
#include "util/files.h"
#include "util/log.h"

namespace evalrun {

std::vector<std::string> WriteScenePictures(const std::string& folder, const Experiment& experiment,
                                            const Catalog& catalog,
                                            const std::vector<TrialRow>& rows) {
  const SceneSourceOptions& scenes = experiment.options.scenes;
  std::vector<std::string> written;
  if (scenes.files.empty() || !scenes.pictures) return written;
  const std::vector<std::vector<nlohmann::json>> conditions =
      SweepConditions(experiment.options.sweep);
  const std::string config_dir =
      std::filesystem::path(experiment.config_path).parent_path().string();
  std::map<std::string, size_t> object_index;
  for (size_t o = 0; o < catalog.objects.size(); ++o) object_index[catalog.objects[o].id] = o;
  std::map<size_t, std::vector<Eigen::Vector3f>> outline;
  auto points_of = [&](size_t o) -> const std::vector<Eigen::Vector3f>& {
    auto it = outline.find(o);
    if (it == outline.end()) it = outline.emplace(o, OutlinePoints(catalog.objects[o])).first;
    return it->second;
  };
  std::error_code ec;
  std::filesystem::create_directories(folder + "/pictures", ec);
  for (size_t f = 0; f < scenes.files.size(); ++f) {
    const SceneFileOptions& file = scenes.files[f];
    LoadedScene scene;
    try {
      scene = LoadScene(file, config_dir);
    } catch (const InputError&) {
      continue;
    }
    const std::optional<Pose> truth = TruthPose(file);
    const auto truth_object = object_index.find(file.object);
    for (const TrialRow& row : rows) {
      if (row.detection || row.view != static_cast<int>(f)) continue;
      const size_t condition = static_cast<size_t>(
          std::find(conditions.begin(), conditions.end(), row.condition) - conditions.begin());
      std::vector<OverlayPose> poses;
      if (truth && truth_object != object_index.end())
        poses.push_back({points_of(truth_object->second), *truth, {40, 220, 40}, "truth"});
      const auto predicted = object_index.find(row.predicted_object);
      std::string label = fmt::format("{}: {}", row.descriptor, StatusName(row.status));
      const std::optional<Pose> estimate = row.EstimatedPose();
      if (estimate && predicted != object_index.end()) {
        label = fmt::format("{}: {} ({})", row.descriptor, row.predicted_object,
                            StatusName(row.status));
        poses.push_back({points_of(predicted->second), *estimate, {255, 140, 0}, label});
      } else {
        // No pose to draw: the label alone says what the row found.
        poses.push_back({{}, Pose{}, {255, 140, 0}, label});
      }
      const std::string path =
          PathInside(folder, fmt::format("pictures/scene{:03d}_c{}_{}.png", f, condition,
                                         SafeFileName(row.descriptor)));
      WritePoseOverlayPng(path, scene.view.intrinsics, scene.view.rgb, poses);
      written.push_back(path);
    }
  }
  Log(LogLevel::kInfo, "pictures: {} written under {}/pictures", written.size(), folder);
  return written;
}

}  // namespace evalrun
