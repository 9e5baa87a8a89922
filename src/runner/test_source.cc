#include "runner/test_source.h"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "geometry/angles.h"
#include "preprocess/backproject.h"
#include "preprocess/pipeline.h"
#include "preprocess/view_io.h"
#include "runner/scene_composer.h"
#include "runner/surface.h"
#include "util/error.h"
#include "util/log.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// The columns every source fills the same way.
TrialRow BaseRow(const TestCase& test, int64_t trial, const std::vector<nlohmann::json>& values) {
  TrialRow base;
  base.trial = trial;
  base.condition = values;
  base.view = test.view;
  return base;
}

void SetViewColumns(const ViewPoint& view_point, TrialRow* row) {
  row->view_azimuth_deg = RadToDeg(view_point.azimuth);
  row->view_elevation_deg = RadToDeg(view_point.elevation);
  row->view_roll_deg = RadToDeg(view_point.roll);
  row->view_distance_m = view_point.distance;
}

// The seed of the pipelines' draws (Scaling Series) in one test case: the object and the view,
// not the condition (common random numbers across a sweep).
uint64_t PipelineSeed(const ExperimentOptions& options, const std::string& object, int view) {
  return DeriveSeed(options.seed, {"scaling-series", object, std::to_string(view)});
}

// Test views per object, the same in every condition unless it changes the test options: every
// condition sees the same views (paired comparisons).
std::vector<TestCase> ObjectViews(size_t condition, const ExperimentOptions& options,
                                  const Catalog& catalog) {
  std::vector<TestCase> plan;
  for (size_t o = 0; o < catalog.objects.size(); ++o) {
    Rng rng = MakeRng(options.seed, {"views", "test", catalog.objects[o].id});
    const std::vector<ViewPoint> views = options.test.Generate(rng);
    for (size_t v = 0; v < views.size(); ++v)
      plan.push_back({condition, o, static_cast<int>(v), views[v]});
  }
  return plan;
}

// A source of one sweep condition: its experiment and values.
class ConditionSource : public TestSource {
 public:
  ConditionSource(const Experiment& condition, std::vector<nlohmann::json> values)
      : condition_(condition), values_(std::move(values)) {}

 protected:
  const Experiment& condition_;
  std::vector<nlohmann::json> values_;
};

// The test views of every catalog object (test.sampler grid, fibonacci, random or surface).
class ObjectViewSource : public ConditionSource {
 public:
  using ConditionSource::ConditionSource;
  std::vector<TestCase> Plan(size_t condition, const Catalog& catalog) const override {
    return ObjectViews(condition, condition_.options, catalog);
  }
};

// Rendered views of the catalog's objects: composed into the configured test scene, perturbed
// and preprocessed.
class RenderedSource : public ObjectViewSource {
 public:
  RenderedSource(const Experiment& base, const Experiment& condition,
                 std::vector<nlohmann::json> values)
      : ObjectViewSource(condition, std::move(values)), base_(base) {}

  PreparedCase Prepare(const TestCase& test, int64_t trial, const Catalog& catalog,
                       const ObjectModels& models, Workspace* w) const override {
    (void)models;
    const ExperimentOptions& options = condition_.options;
    const uint64_t seed = base_.options.seed;
    const ObjectModel& object = catalog.objects[test.object];
    const std::string view_name = std::to_string(test.view);
    PreparedCase prepared;
    prepared.base = BaseRow(test, trial, values_);
    prepared.base.object = object.id;
    SetViewColumns(test.view_point, &prepared.base);
    prepared.seed = PipelineSeed(options, object.id, test.view);
    if (w->renderer == nullptr)
      w->renderer = CreateOsmesaRenderer(base_.options.camera, base_.options.render);

    // Perturbation seeds name the object and view but not the condition: every condition of a
    // sweep draws the same random numbers (common random numbers), so the difference between
    // two columns is the swept parameter's effect, not a different noise sample.
    RenderSetup setup{CamFromModelForView(test.view_point), options.lighting};
    PerturbationRecord record;
    Timer timer;
    Rng before = MakeRng(seed, {"perturb-before", object.id, view_name});
    condition_.perturb->BeforeRender(&setup, &record, before);
    // Like the perturbations', the scene's draws do not name the condition: every condition
    // places the same distractors (where their views allow it).
    Rng scene_rng = MakeRng(seed, {"test-scene", object.id, view_name});
    ComposeTestView(*w->renderer, catalog.objects, test.object, setup.cam_from_model,
                    setup.lighting, options.test_scene, scene_rng, &w->clean);
    w->clean.object_id = object.id;
    const RenderedView* view = &w->clean;
    if (!condition_.perturb->empty()) {
      Rng after = MakeRng(seed, {"perturb-after", object.id, view_name});
      // A copy: the renderer clears only what it drew last, and noise reaches the background.
      condition_.perturb->Apply(w->clean, &w->perturbed, &record, after);
      view = &w->perturbed;
    }
    prepared.base.t_render_ms = timer.ElapsedMs();
    // What the perturbations achieved, a trials.csv column each (an occlusion sweep can be
    // plotted against the fraction actually hidden).
    for (const auto& [key, value] : record.values) prepared.base.extras["achieved." + key] = value;
    timer.Restart();
    BackProject(*view, &w->cloud);
    PreparedView& prepared_view = prepared.views.emplace_back();
    prepared_view.observation.points =
        Preprocess(w->cloud, view->mask, view->intrinsics, options.preprocess);
    prepared_view.observation.view = view;
    prepared_view.observation.id = fmt::format("{}/test/{}", object.id, test.view);
    prepared.base.points = prepared_view.observation.points.size();
    prepared.base.t_preprocess_ms = timer.ElapsedMs();
    prepared_view.base = prepared.base;
    prepared.lighting = setup.lighting;
    prepared.truth = {test.object, setup.cam_from_model};
    return prepared;
  }

 private:
  const Experiment& base_;
};

// Whole-object observations (test.sampler "surface"): not rendered, perturbed (refused at
// load) or preprocessed; the sample is the input.
class SurfaceSource : public ObjectViewSource {
 public:
  using ObjectViewSource::ObjectViewSource;

  PreparedCase Prepare(const TestCase& test, int64_t trial, const Catalog& catalog,
                       const ObjectModels& models, Workspace* w) const override {
    (void)models, (void)w;
    const ExperimentOptions& options = condition_.options;
    const ObjectModel& object = catalog.objects[test.object];
    PreparedCase prepared;
    prepared.base = BaseRow(test, trial, values_);
    prepared.base.object = object.id;
    prepared.seed = PipelineSeed(options, object.id, test.view);
    Timer timer;
    SurfaceView surface = MakeSurfaceView(object, options.test, options.seed, "test", test.view);
    prepared.base.t_render_ms = timer.ElapsedMs();
    SetViewColumns(surface.view_point, &prepared.base);
    PreparedView& view = prepared.views.emplace_back();
    view.observation.points = std::move(surface.points);
    view.observation.id = fmt::format("{}/test/{}", object.id, test.view);
    prepared.base.points = view.observation.points.size();
    view.base = prepared.base;
    prepared.truth = {test.object, surface.cam_from_model};
    return prepared;
  }
};

// Real captures (config `scenes`): each file is loaded, segmented into clusters (each one an
// observation with the scene's image and the cluster's mask), and the whole image is kept for
// the pipelines that segment it themselves.
class CaptureSource : public ConditionSource {
 public:
  using ConditionSource::ConditionSource;

  std::vector<TestCase> Plan(size_t condition, const Catalog& catalog) const override {
    std::vector<TestCase> plan;
    const std::vector<SceneFileOptions>& files = condition_.options.scenes.files;
    for (size_t f = 0; f < files.size(); ++f) {
      size_t truth = TrialInput::kNoObject;
      if (!files[f].object.empty()) {
        if (files[f].object == kNoObjectInScene) {
          // A scene without the dataset's objects: its truth is that none is there.
          if (std::any_of(catalog.objects.begin(), catalog.objects.end(),
                          [](const ObjectModel& o) { return o.id == kNoObjectInScene; }))
            throw InputError(fmt::format(
                "{}: scenes.files[{}].object: \"none\" means a scene without the dataset's "
                "objects, and the dataset has an object of that id: expected another id for it",
                condition_.config_path, f));
          plan.push_back({condition, truth, static_cast<int>(f), ViewPoint{}});
          continue;
        }
        const auto it = std::find_if(catalog.objects.begin(), catalog.objects.end(),
                                     [&](const ObjectModel& o) { return o.id == files[f].object; });
        if (it == catalog.objects.end())
          throw InputError(fmt::format(
              "{}: scenes.files[{}].object: expected an object of the dataset, found '{}'",
              condition_.config_path, f, files[f].object));
        truth = static_cast<size_t>(it - catalog.objects.begin());
      }
      plan.push_back({condition, truth, static_cast<int>(f), ViewPoint{}});
    }
    return plan;
  }

  PreparedCase Prepare(const TestCase& test, int64_t trial, const Catalog& catalog,
                       const ObjectModels& models, Workspace* w) const override;
};

PreparedCase CaptureSource::Prepare(const TestCase& test, int64_t trial, const Catalog& catalog,
                                    const ObjectModels& models, Workspace* w) const {
  (void)catalog;
  const ExperimentOptions& options = condition_.options;
  const SceneSourceOptions& scenes = options.scenes;
  const SceneFileOptions& file = scenes.files[static_cast<size_t>(test.view)];
  const bool has_truth = test.object != TrialInput::kNoObject;
  PreparedCase prepared;
  prepared.scene = true;
  prepared.base = BaseRow(test, trial, values_);
  prepared.base.object = file.object;
  prepared.truth_id = file.object;
  prepared.lighting = options.lighting;
  prepared.seed = PipelineSeed(options, has_truth ? file.object : "scene", test.view);
  Timer timer;
  try {
    w->scene =
        LoadScene(file, std::filesystem::path(condition_.config_path).parent_path().string());
  } catch (const InputError& e) {
    Log(LogLevel::kWarning, "{}", e.what());
    prepared.failure = e.what();
    return prepared;
  }
  const LoadedScene& scene = w->scene;
  prepared.has_colour = scene.has_color;
  prepared.base.t_render_ms = timer.ElapsedMs();  // reading the capture stands in for rendering
  timer.Restart();
  const SceneClusters clusters = ClusterScene(scene, scenes);
  prepared.truth_cluster =
      TruthCluster(clusters, scene.view.intrinsics, file,
                   has_truth ? models.pose[test.object].points() : std::vector<Eigen::Vector3f>{});
  prepared.truth = {test.object, TruthPose(file), file.object == kNoObjectInScene};
  const double cluster_ms = timer.ElapsedMs();
  Log(LogLevel::kInfo, "{}: pinhole {}; {} clusters{}{}", scene.path, scene.pinhole_note,
      clusters.clusters.size(), clusters.plane_found ? " after removing a plane" : "",
      prepared.truth_cluster >= 0
          ? fmt::format(", the object is cluster {}", prepared.truth_cluster)
          : "");
  // Each cluster is a test view of its own, with the scene's image and the cluster's mask.
  PreprocessOptions preprocess = options.preprocess;
  preprocess.segmentation.enabled = false;
  const size_t count = clusters.clusters.size();
  if (w->clusters.size() < count) w->clusters.resize(count);
  for (size_t k = 0; k < count; ++k) {
    timer.Restart();
    RenderedView& cluster_view = w->clusters[k];
    cluster_view = scene.view;
    cluster_view.mask = clusters.clusters[k].mask;
    PreparedView& view = prepared.views.emplace_back();
    view.observation.points =
        Preprocess(scene.cloud, cluster_view.mask, scene.view.intrinsics, preprocess);
    view.observation.view = &cluster_view;
    view.observation.id = fmt::format("scene{}/cluster{}", test.view, k);
    view.base = prepared.base;
    view.base.cluster = static_cast<int>(k);
    view.base.detection = true;
    view.base.points = view.observation.points.size();
    view.base.t_preprocess_ms = timer.ElapsedMs();
    prepared.base.t_preprocess_ms += view.base.t_preprocess_ms;
  }
  prepared.base.t_preprocess_ms += cluster_ms;
  // The whole image for the pipelines that segment it themselves, the object's cluster as its
  // mask (no mask without one).
  w->cluster = scene.view;
  w->cluster.mask = prepared.truth_cluster >= 0
                        ? clusters.clusters[static_cast<size_t>(prepared.truth_cluster)].mask
                        : std::vector<uint8_t>(scene.view.mask.size(), 0);
  PreparedView& whole = prepared.whole.emplace();
  whole.observation.view = &w->cluster;
  whole.observation.id = fmt::format("scene{}", test.view);
  whole.base = prepared.base;
  return prepared;
}

}  // namespace

const RenderedView* TestView(const PreparedCase& prepared) {
  if (prepared.scene) return prepared.whole ? prepared.whole->observation.view : nullptr;
  return prepared.views.empty() ? nullptr : prepared.views.front().observation.view;
}

bool WriteTestView(const PreparedCase& prepared, const std::string& folder) {
  const RenderedView* view = TestView(prepared);
  if (view == nullptr) return false;
  WriteViewFiles(*view, prepared.lighting, folder);
  return true;
}

std::string TestViewFolder(const TestCase& test, const std::string& object_id) {
  return fmt::format("c{}/{}/test_{:04d}", test.condition, object_id, test.view);
}

std::unique_ptr<TestSource> CreateTestSource(const Experiment& base, const Experiment& condition,
                                             const std::vector<nlohmann::json>& condition_values) {
  const ExperimentOptions& options = condition.options;
  if (!options.scenes.files.empty())
    return std::make_unique<CaptureSource>(condition, condition_values);
  if (options.test.sampler == ViewSetOptions::Sampler::kSurface)
    return std::make_unique<SurfaceSource>(condition, condition_values);
  return std::make_unique<RenderedSource>(base, condition, condition_values);
}

}  // namespace evalrun
