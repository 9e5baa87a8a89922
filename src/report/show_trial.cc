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

// One sweep condition: its values, the experiment with them applied, its test cases.
struct PlannedCondition {
  std::vector<nlohmann::json> values;
  Experiment experiment;
  std::vector<TestCase> cases;
};

}  // namespace

struct RunViews::State {
  std::string folder;
  Experiment experiment;
  Catalog catalog;
  ObjectModels models;
  std::map<std::string, size_t> object_index;
  std::vector<PlannedCondition> conditions;
  Workspace workspace;
  PreparedCase prepared;
};

RunViews::RunViews(const std::string& results_folder) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.folder = results_folder;
  const std::string manifest_path = results_folder + "/manifest.json";
  const nlohmann::json manifest = nlohmann::json::parse(ReadFile(manifest_path), nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object())
    throw InputError(manifest_path + ": expected the manifest.json of a finished run");
  s.experiment = ExperimentFromManifest(manifest, manifest_path);
  s.catalog = LoadCatalog(s.experiment.dataset_path, s.experiment.options.objects);
  for (const ObjectModel& object : s.catalog.objects)
    s.models.pose.emplace_back(object, static_cast<size_t>(s.experiment.options.pose.model_points),
                               DeriveSeed(s.experiment.options.seed, {"pose-model", object.id}));
  for (size_t o = 0; o < s.catalog.objects.size(); ++o) s.object_index[s.catalog.objects[o].id] = o;
  const std::vector<std::vector<nlohmann::json>> conditions =
      SweepConditions(s.experiment.options.sweep);
  for (size_t c = 0; c < conditions.size(); ++c) {
    Experiment condition = ApplyCondition(s.experiment, conditions[c]);
    std::vector<TestCase> cases =
        CreateTestSource(s.experiment, condition, conditions[c])->Plan(c, s.catalog);
    s.conditions.push_back({conditions[c], std::move(condition), std::move(cases)});
  }
}

RunViews::~RunViews() = default;

const std::vector<SweepAxis>& RunViews::sweep() const { return state_->experiment.options.sweep; }

const PreparedCase& RunViews::Prepare(long long trial) {
  State& s = *state_;
  // The plan's test case `trial`: conditions in order, each its source's cases.
  size_t offset = 0;
  for (const PlannedCondition& condition : s.conditions) {
    if (trial >= 0 && static_cast<size_t>(trial) < offset + condition.cases.size()) {
      s.prepared = CreateTestSource(s.experiment, condition.experiment, condition.values)
                       ->Prepare(condition.cases[static_cast<size_t>(trial) - offset], trial,
                                 s.catalog, s.models, &s.workspace);
      if (!s.prepared.failure.empty())
        throw InputError(fmt::format("{}: trial {}: {}", s.folder, trial, s.prepared.failure));
      return s.prepared;
    }
    offset += condition.cases.size();
  }
  throw InputError(fmt::format("{}: trial: expected a trial of the run (0 to {}), found {}",
                               s.folder, offset == 0 ? 0 : offset - 1, trial));
}

std::vector<OverlayPose> RunViews::Poses(const TrialRow& row, const PreparedCase& prepared) const {
  const State& s = *state_;
  std::vector<OverlayPose> poses;
  const auto truth =
      s.object_index.find(prepared.truth_id.empty() ? row.object : prepared.truth_id);
  if (prepared.truth.cam_from_model && truth != s.object_index.end())
    poses.push_back({OutlinePoints(s.catalog.objects[truth->second]),
                     *prepared.truth.cam_from_model,
                     {40, 220, 40},
                     "truth: " + row.object});
  const auto predicted = s.object_index.find(row.predicted_object);
  const std::optional<Pose> estimate = row.EstimatedPose();
  const std::string label = fmt::format("{}: {} ({})", row.descriptor,
                                        row.predicted_object.empty() ? "-" : row.predicted_object,
                                        StatusName(row.status));
  if (estimate && predicted != s.object_index.end())
    poses.push_back(
        {OutlinePoints(s.catalog.objects[predicted->second]), *estimate, {255, 140, 0}, label});
  else
    poses.push_back({{}, Pose{}, {255, 140, 0}, label});
  return poses;
}

ShowResult ShowTrial(const std::string& results_folder, long long trial,
                     const std::string& out_folder) {
  RunViews views(results_folder);
  const PreparedCase& prepared = views.Prepare(trial);
  ShowResult result;
  if (!WriteTestView(prepared, out_folder))
    throw InputError(fmt::format(
        "{}: trial {}: a whole-object observation (test.sampler \"surface\") has no image to show",
        results_folder, trial));
  for (const char* file : {"rgb.png", "depth.png", "mask.png", "cloud.pcd", "view.json"})
    result.files.push_back(out_folder + "/" + file);

  // Each row's estimate over the view, beside the truth.
  const RenderedView& view = *TestView(prepared);
  for (const TrialRow& row : ReadTrialsCsv(results_folder + "/trials.csv", views.sweep())) {
    if (row.trial != trial || row.detection) continue;
    const std::string path =
        PathInside(out_folder, fmt::format("overlay_{}.png", SafeFileName(row.descriptor)));
    WritePoseOverlayPng(path, view.intrinsics, view.rgb, views.Poses(row, prepared));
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
