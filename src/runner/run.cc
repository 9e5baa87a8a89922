#include "runner/run.h"

#include <algorithm>
#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "descriptors/descriptor.h"
#include "metrics/model_distance.h"
#include "pose/render_refine.h"
#include "runner/journal.h"
#include "runner/pipeline.h"
#include "runner/progress.h"
#include "runner/scaling_series_pipeline.h"
#include "runner/scene_select.h"
#include "runner/scoring.h"
#include "runner/test_source.h"
#include "runner/training_store.h"
#include "util/error.h"
#include "util/files.h"
#include "util/hash.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// What every test case of one sweep condition shares.
struct ConditionState {
  Experiment experiment;  // with the condition applied
  std::vector<nlohmann::json> values;
  std::unique_ptr<TestSource> source;
  std::vector<std::unique_ptr<Pipeline>> pipelines;  // one per descriptors[] entry
};

// The plan: conditions x test cases (conditions x objects x test views, in this order), and
// this shard's part of it (every shard_count-th test case).
struct Plan {
  std::vector<std::unique_ptr<ConditionState>> conditions;
  std::vector<TestCase> cases;
  std::vector<size_t> mine;  // indices into cases
  std::vector<bool> condition_needed;
};

// Refuses a plan above limits.max_trials before condition `c`'s test cases are made (they
// could exhaust memory), counting the cases of the conditions before it and at most
// `condition`'s views per object.
void CheckPlanSize(const Experiment& experiment, const Catalog& catalog, size_t conditions,
                   size_t c, size_t planned_cases, const ExperimentOptions& condition) {
  const int64_t rows = std::max<int64_t>(1, static_cast<int64_t>(experiment.descriptors.size()));
  const int64_t cases =
      condition.scenes.files.empty()
          ? static_cast<int64_t>(catalog.objects.size()) * condition.test.MaxCount()
          : static_cast<int64_t>(condition.scenes.files.size());
  const int64_t trials = (static_cast<int64_t>(planned_cases) + cases) * rows;
  const int64_t limit = experiment.options.limits.max_trials;
  if (trials > limit)
    throw InputError(fmt::format(
        "{}: limits.max_trials: expected a plan of at most {} trials, found {} ({} test cases x "
        "{} rows) in the first {} of {} conditions; raise limits.max_trials to run it",
        experiment.document.OriginOf("limits.max_trials"), limit, trials,
        static_cast<int64_t>(planned_cases) + cases, rows, c + 1, conditions));
}

Plan MakePlan(const Experiment& experiment, const Catalog& catalog, const ObjectModels& models,
              const RunSettings& settings) {
  Plan plan;
  for (const auto& values : SweepConditions(experiment.options.sweep)) {
    auto state = std::make_unique<ConditionState>();
    state->experiment = ApplyCondition(experiment, values);
    state->values = values;
    plan.conditions.push_back(std::move(state));
  }
  for (size_t c = 0; c < plan.conditions.size(); ++c) {
    ConditionState& condition = *plan.conditions[c];
    CheckPlanSize(experiment, catalog, plan.conditions.size(), c, plan.cases.size(),
                  condition.experiment.options);
    condition.source = CreateTestSource(experiment, condition.experiment, condition.values);
    const std::vector<TestCase> cases = condition.source->Plan(c, catalog);
    plan.cases.insert(plan.cases.end(), cases.begin(), cases.end());
    EVALRUN_CHECK(condition.experiment.descriptors.size() == experiment.descriptors.size(),
                  "a condition changed the descriptor list");
    for (size_t d = 0; d < condition.experiment.descriptors.size(); ++d) {
      PipelineContext context;
      context.condition = &condition.experiment;
      context.entry = d;
      context.catalog = &catalog;
      context.models = &models;
      context.threads = settings.threads;
      condition.pipelines.push_back(CreatePipeline(context));
    }
  }
  plan.condition_needed.assign(plan.conditions.size(), false);
  for (size_t i = 0; i < plan.cases.size(); ++i) {
    if (static_cast<int>(i % settings.shard_count) != settings.shard_index) continue;
    plan.mine.push_back(i);
    plan.condition_needed[plan.cases[i].condition] = true;
  }
  return plan;
}

// Per catalog object, what pose estimation and the metrics share; Scaling Series' distance
// fields when a pipeline needs them. The fields come from the base options: a sweep of
// pose.scaling_series keys changes the search, not the fields (a larger swept initial epsilon
// reads the field's outside estimate).
void BuildObjectModels(const Experiment& experiment, const Catalog& catalog, const Plan& plan,
                       int threads, ObjectModels* models) {
  const ExperimentOptions& options = experiment.options;
  for (const ObjectModel& object : catalog.objects) {
    models->pose.emplace_back(object, static_cast<size_t>(options.pose.model_points),
                              DeriveSeed(options.seed, {"pose-model", object.id}));
    models->axes.push_back(PrincipalAxes(models->pose.back()));
    models->metric.emplace_back(
        SubsamplePoints(object.mesh.positions,
                        static_cast<size_t>(options.metrics.max_model_points)),
        object.symmetry);
  }
  bool needs_fields = false;
  for (const auto& condition : plan.conditions) {
    for (const auto& pipeline : condition->pipelines)
      needs_fields |= pipeline->needs().distance_fields;
    if (condition->experiment.options.pose.scaling_series.field_cell_mm !=
        options.pose.scaling_series.field_cell_mm)
      throw InputError(experiment.config_path +
                       ": sweep: expected pose.scaling_series.field_cell_mm to stay the same in "
                       "every condition (the distance fields are built once per run), found " +
                       ConditionLabel(options.sweep, condition->values));
  }
  if (!needs_fields) return;
  Timer timer;
  models->fields = BuildDistanceFields(models->pose, options.pose.scaling_series, threads,
                                       experiment.config_path);
  Log(LogLevel::kInfo, "scaling series: distance fields of {} objects in {:.2f} s",
      models->fields.size(), timer.ElapsedSeconds());
}

// Trains every pipeline of the conditions this shard runs: each condition's databases in one
// pass, everything shared by key across conditions (a sweep over test perturbations trains
// once). train[condition * pipelines + pipeline] says what each took.
std::vector<TrainInfo> TrainPipelines(const Plan& plan, TrainingStore* store) {
  const size_t count = plan.conditions.front()->pipelines.size();
  std::vector<TrainInfo> train(plan.conditions.size() * count);
  for (size_t c = 0; c < plan.conditions.size(); ++c) {
    if (!plan.condition_needed[c]) continue;
    const ConditionState& condition = *plan.conditions[c];
    for (const auto& pipeline : condition.pipelines) pipeline->RequestTraining(store);
    store->TrainRequested(condition.experiment);
    for (size_t d = 0; d < count; ++d) train[c * count + d] = condition.pipelines[d]->Train(store);
  }
  return train;
}

TrialRow FailedRow(TrialRow row, const std::string& label, const std::string& message) {
  row.descriptor = label;
  row.status = TrialStatus::kFailed;
  row.message = message;
  return row;
}

// One pipeline on one prepared view, scored.
TrialRow RunPipeline(const ConditionState& condition, size_t d, const PreparedView& view,
                     const PreparedCase& prepared, Renderer* renderer, SignatureMemo* memo,
                     const Catalog& catalog, const ObjectModels& models) {
  const DescriptorEntry& entry = condition.experiment.descriptors[d];
  const Pipeline& pipeline = *condition.pipelines[d];
  TrialRow row = view.base;
  row.descriptor = entry.label;
  if (!prepared.has_colour && pipeline.needs().colour)
    return FailedRow(row, entry.label,
                     fmt::format("{} needs colour, and the scene has none (no rgb/rgba field or "
                                 "image)",
                                 entry.label));
  TrialInput input;
  input.observation = &view.observation;
  input.true_object = prepared.truth.object;
  input.scene = prepared.scene;
  input.seed = prepared.seed;
  input.renderer = renderer;
  input.signatures = memo;
  return ScoreOutcome(row, pipeline.Run(input), prepared.truth, view.observation.view, catalog,
                      models, condition.experiment.options.metrics.success);
}

// A capture: every cluster through the pipelines that take the segmentation as given (detection
// rows), the whole-image pipelines once on the image, and per pipeline the scene's row
// (SelectSceneRow); the scene rows in pipeline order, then the detections.
std::vector<TrialRow> RunScene(const ConditionState& condition, const PreparedCase& prepared,
                               const Catalog& catalog, const ObjectModels& models) {
  const std::vector<DescriptorEntry>& entries = condition.experiment.descriptors;
  std::vector<std::vector<TrialRow>> per_row(entries.size());
  std::vector<TrialRow> detections;
  for (const PreparedView& view : prepared.views) {
    SignatureMemo memo;
    for (size_t d = 0; d < entries.size(); ++d) {
      if (condition.pipelines[d]->needs().whole_image) continue;
      TrialRow row =
          view.observation.points.empty()
              ? FailedRow(view.base, entries[d].label,
                          "empty view: no object points after preprocessing")
              : RunPipeline(condition, d, view, prepared, nullptr, &memo, catalog, models);
      per_row[d].push_back(row);
      detections.push_back(std::move(row));
    }
  }
  std::vector<TrialRow> rows;
  SignatureMemo memo;
  for (size_t d = 0; d < entries.size(); ++d) {
    if (condition.pipelines[d]->needs().whole_image) {
      rows.push_back(
          RunPipeline(condition, d, *prepared.whole, prepared, nullptr, &memo, catalog, models));
      continue;
    }
    TrialRow scene_row = prepared.base;
    scene_row.descriptor = entries[d].label;
    rows.push_back(
        SelectSceneRow(per_row[d], prepared.truth_id, prepared.truth_cluster, scene_row));
  }
  for (TrialRow& row : detections) rows.push_back(std::move(row));
  return rows;
}

// Every pipeline on one prepared test case, in row order.
std::vector<TrialRow> RunTestCase(const ConditionState& condition, const PreparedCase& prepared,
                                  Renderer* renderer, const Catalog& catalog,
                                  const ObjectModels& models) {
  const std::vector<DescriptorEntry>& entries = condition.experiment.descriptors;
  std::vector<TrialRow> rows;
  if (!prepared.failure.empty()) {
    for (const DescriptorEntry& entry : entries)
      rows.push_back(FailedRow(prepared.base, entry.label, prepared.failure));
    return rows;
  }
  if (prepared.scene) return RunScene(condition, prepared, catalog, models);
  const PreparedView& view = prepared.views.front();
  // Render-and-compare draws with the worker's renderer: rendered test views only.
  Renderer* compare = view.observation.view != nullptr ? renderer : nullptr;
  SignatureMemo memo;
  for (size_t d = 0; d < entries.size(); ++d)
    rows.push_back(RunPipeline(condition, d, view, prepared, compare, &memo, catalog, models));
  return rows;
}

// The journal of this run and shard in `settings.out_folder` (none without one), with what
// an earlier, killed run of it finished (only this shard's test cases).
std::unique_ptr<Journal> OpenJournal(const Experiment& experiment, const std::string& inputs_hash,
                                     const Plan& plan, const RunSettings& settings,
                                     std::map<int64_t, std::vector<TrialRow>>* finished) {
  if (settings.out_folder.empty()) return nullptr;
  const nlohmann::json header{
      {"config_hash", experiment.hash},
      {"inputs_hash", inputs_hash},
      {"shard", fmt::format("{}/{}", settings.shard_index + 1, settings.shard_count)},
      {"test_cases", plan.cases.size()}};
  auto journal = std::make_unique<Journal>(
      settings.out_folder + "/" + kJournalFile, header,
      std::vector<std::string>{"config_hash", "inputs_hash", "shard"}, settings.resume, finished);
  for (auto it = finished->begin(); it != finished->end();) {
    const bool ours = it->first >= 0 && static_cast<size_t>(it->first) < plan.cases.size() &&
                      static_cast<int>(it->first % settings.shard_count) == settings.shard_index;
    it = ours ? std::next(it) : finished->erase(it);
  }
  return journal;
}

// Runs the test cases of `to_run` on `threads` workers, each with its own buffers and
// renderer, journaling each one as it finishes; rows land at their test case's index. With a
// views folder, every rendered test view is written under it.
void Execute(const Plan& plan, const std::vector<size_t>& to_run, const Catalog& catalog,
             const ObjectModels& models, int threads, const std::string& views_folder,
             Journal* journal, Progress* progress, std::vector<std::vector<TrialRow>>* case_rows) {
  std::atomic<size_t> next{0};
  ParallelFor(static_cast<size_t>(threads), threads, [&](size_t, int) {
    Workspace workspace;
    for (size_t n = next.fetch_add(1); n < to_run.size(); n = next.fetch_add(1)) {
      const size_t index = to_run[n];
      const TestCase& test = plan.cases[index];
      const ConditionState& condition = *plan.conditions[test.condition];
      const PreparedCase prepared =
          condition.source->Prepare(test, static_cast<int64_t>(index), catalog, models, &workspace);
      if (!views_folder.empty() && !prepared.scene)
        WriteTestView(prepared, PathInside(views_folder,
                                           TestViewFolder(test, catalog.objects[test.object].id)));
      std::vector<TrialRow> rows =
          RunTestCase(condition, prepared, workspace.renderer.get(), catalog, models);
      if (journal != nullptr) journal->Record(static_cast<int64_t>(index), rows);
      (*case_rows)[index] = std::move(rows);
      progress->Advance();
    }
  });
}

}  // namespace

std::string InputsHash(const Experiment& experiment, const Catalog& catalog) {
  Hasher hasher;
  for (const ObjectModel& object : catalog.objects) hasher.Add(object.id).Add(object.content_hash);
  const std::string config_dir = ParentFolder(experiment.config_path);  // as LoadScene resolves
  for (const SceneFileOptions& scene : experiment.options.scenes.files)
    for (const std::string& file : {scene.file, scene.rgb}) {
      if (file.empty()) continue;
      std::string bytes;
      try {
        bytes = ReadFile(ResolvePath(config_dir, file));
      } catch (const InputError&) {
        bytes = "(unreadable)";  // its trials fail and say why
      }
      hasher.Add(file).Add(bytes);
    }
  return hasher.HexDigest();
}

RunResult RunExperiment(const Experiment& experiment, const Catalog& catalog,
                        const RunSettings& settings) {
  EVALRUN_CHECK(settings.shard_count >= 1 && settings.shard_index >= 0 &&
                    settings.shard_index < settings.shard_count,
                "shard index out of range");
  if (experiment.descriptors.empty())
    throw InputError(experiment.config_path +
                     ": descriptors: expected at least one descriptor, found none (known: " +
                     fmt::format("{}", fmt::join(DescriptorNames(), ", ")) + ")");
  RunResult result;
  result.threads = ResolveThreadCount(settings.threads);
  Timer wall;

  ObjectModels models;
  const Plan plan = MakePlan(experiment, catalog, models, settings);
  result.test_cases_total = plan.cases.size();
  result.test_cases = plan.mine.size();
  // The journal first: a journal of another run fails before any training.
  std::map<int64_t, std::vector<TrialRow>> finished;
  result.inputs_hash = InputsHash(experiment, catalog);  // reads every scene file: once
  const std::unique_ptr<Journal> journal =
      OpenJournal(experiment, result.inputs_hash, plan, settings, &finished);
  result.test_cases_resumed = finished.size();
  if (!finished.empty())
    Log(LogLevel::kInfo, "resuming: {} of {} test cases already done", finished.size(),
        plan.mine.size());

  BuildObjectModels(experiment, catalog, plan, settings.threads, &models);
  TrainSettings train_settings;
  train_settings.threads = settings.threads;
  train_settings.cache_folder = settings.cache_folder;
  train_settings.progress = settings.progress;
  TrainingStore store(catalog, train_settings);
  result.train = TrainPipelines(plan, &store);

  if (journal) journal->Open();
  std::vector<size_t> to_run;
  for (size_t i : plan.mine)
    if (!finished.count(static_cast<int64_t>(i))) to_run.push_back(i);
  std::vector<std::vector<TrialRow>> case_rows(plan.cases.size());
  for (auto& [index, rows] : finished) case_rows[static_cast<size_t>(index)] = std::move(rows);
  if (!to_run.empty())
    Log(LogLevel::kInfo, "testing: {} test cases x {} descriptors on {} threads", to_run.size(),
        experiment.descriptors.size(), result.threads);
  Progress progress("testing", plan.mine.size(), settings.progress,
                    plan.mine.size() - to_run.size());
  Execute(plan, to_run, catalog, models, result.threads, settings.views_folder, journal.get(),
          &progress, &case_rows);
  progress.Finish();

  for (size_t i : plan.mine)
    for (TrialRow& row : case_rows[i]) result.rows.push_back(std::move(row));
  result.wall_seconds = wall.ElapsedSeconds();
  return result;
}

}  // namespace evalrun
