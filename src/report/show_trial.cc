#include "report/show_trial.h"

#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "report/pose_overlay.h"
#include "report/run_report.h"
#include "runner/experiment.h"
#include "runner/pipeline.h"
#include "runner/test_source.h"
#include "util/error.h"
#include "util/files.h"
#include "util/random.h"

namespace evalrun {
namespace {

struct FoundCase {
  std::vector<nlohmann::json> values;  // of the sweep's axes
  Experiment condition;                // the experiment with them applied
  TestCase test;
};

// The plan's test case `trial` (conditions in order, each its source's cases).
FoundCase FindTestCase(const Experiment& experiment, const Catalog& catalog, long long trial,
                       const std::string& folder) {
  const std::vector<std::vector<nlohmann::json>> conditions =
      SweepConditions(experiment.options.sweep);
  size_t offset = 0;
  for (size_t c = 0; c < conditions.size(); ++c) {
    Experiment condition = ApplyCondition(experiment, conditions[c]);
    const std::vector<TestCase> cases =
        CreateTestSource(experiment, condition, conditions[c])->Plan(c, catalog);
    if (trial >= 0 && static_cast<size_t>(trial) < offset + cases.size())
      return {conditions[c], std::move(condition), cases[static_cast<size_t>(trial) - offset]};
    offset += cases.size();
  }
  throw InputError(fmt::format("{}: trial: expected a trial of the run (0 to {}), found {}", folder,
                               offset == 0 ? 0 : offset - 1, trial));
}

}  // namespace

ShowResult ShowTrial(const std::string& results_folder, long long trial,
                     const std::string& out_folder) {
  const std::string manifest_path = results_folder + "/manifest.json";
  const nlohmann::json manifest = nlohmann::json::parse(ReadFile(manifest_path), nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object())
    throw InputError(manifest_path + ": expected the manifest.json of a finished run");
  const Experiment experiment = ExperimentFromManifest(manifest, manifest_path);
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  const FoundCase found = FindTestCase(experiment, catalog, trial, results_folder);
  ObjectModels models;
  for (const ObjectModel& object : catalog.objects)
    models.pose.emplace_back(object, static_cast<size_t>(experiment.options.pose.model_points),
                             DeriveSeed(experiment.options.seed, {"pose-model", object.id}));
  Workspace workspace;
  const PreparedCase prepared = CreateTestSource(experiment, found.condition, found.values)
                                    ->Prepare(found.test, trial, catalog, models, &workspace);
  if (!prepared.failure.empty())
    throw InputError(fmt::format("{}: trial {}: {}", results_folder, trial, prepared.failure));
  ShowResult result;
  if (!WriteTestView(prepared, out_folder))
    throw InputError(fmt::format(
        "{}: trial {}: a whole-object observation (test.sampler \"surface\") has no image to show",
        results_folder, trial));
  for (const char* file : {"rgb.png", "depth.png", "mask.png", "cloud.pcd", "view.json"})
    result.files.push_back(out_folder + "/" + file);

  // Each row's estimate over the view, beside the truth.
  const RenderedView& view = *TestView(prepared);
  std::map<std::string, size_t> object_index;
  for (size_t o = 0; o < catalog.objects.size(); ++o) object_index[catalog.objects[o].id] = o;
  for (const TrialRow& row :
       ReadTrialsCsv(results_folder + "/trials.csv", experiment.options.sweep)) {
    if (row.trial != trial || row.detection) continue;
    std::vector<OverlayPose> poses;
    const auto truth =
        object_index.find(prepared.truth_id.empty() ? row.object : prepared.truth_id);
    if (prepared.truth.cam_from_model && truth != object_index.end())
      poses.push_back({OutlinePoints(catalog.objects[truth->second]),
                       *prepared.truth.cam_from_model,
                       {40, 220, 40},
                       "truth: " + row.object});
    const auto predicted = object_index.find(row.predicted_object);
    const std::optional<Pose> estimate = row.EstimatedPose();
    const std::string label = fmt::format("{}: {} ({})", row.descriptor,
                                          row.predicted_object.empty() ? "-" : row.predicted_object,
                                          StatusName(row.status));
    if (estimate && predicted != object_index.end())
      poses.push_back(
          {OutlinePoints(catalog.objects[predicted->second]), *estimate, {255, 140, 0}, label});
    else
      poses.push_back({{}, Pose{}, {255, 140, 0}, label});
    const std::string path =
        PathInside(out_folder, fmt::format("overlay_{}.png", SafeFileName(row.descriptor)));
    WritePoseOverlayPng(path, view.intrinsics, view.rgb, poses);
    result.files.push_back(path);
    result.summary += fmt::format(
        "{}: predicted {}, {}{}\n", row.descriptor,
        row.predicted_object.empty() ? "nothing" : row.predicted_object, StatusName(row.status),
        std::isnan(row.rot_err_deg)
            ? ""
            : fmt::format(", {:.1f} deg / {:.1f} mm", row.rot_err_deg, row.trans_err_mm));
  }
  return result;
}

}  // namespace evalrun
