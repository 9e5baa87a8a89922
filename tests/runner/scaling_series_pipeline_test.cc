// The scaling_series pipeline on rendered views of the paper's battery and cup
// (datasets/spacebot.json) plus a look-alike: accuracy on noiseless renders, validation against
// same-coloured clutter, determinism.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dataset/catalog.h"
#include "geometry/view_sampling.h"
#include "metrics/pose_error.h"
#include "perturb/clutter.h"
#include "runner/experiment.h"
#include "runner/run.h"
#include "runner/scaling_series_pipeline.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

// battery, cup, and "decoy": a sphere of the battery's colour (what colour segmentation cannot
// tell from the battery; validation has to).
const Catalog& Objects() {
  static const Catalog* catalog = [] {
    // One file per process: ctest runs this binary's tests in parallel processes, and a
    // shared name let one read the file while another was writing it.
    const std::string path =
        (std::filesystem::temp_directory_path() /
         ("evalrun_scaling_series_test_" + std::to_string(::getpid()) + ".json"))
            .string();
    std::ofstream(path) << R"({"name": "ss_test", "tessellation": {"max_chord_error": 0.0001},
      "objects": [
        {"id": "battery", "shape": "box", "extent": [0.20, 0.04, 0.10], "color": [230, 190, 40],
         "symmetry": {"half_turns_about": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}},
        {"id": "cup", "shape": "cylinder", "radius": 0.08, "height": 0.12, "color": [40, 80, 200],
         "symmetry": {"continuous": [0, 0, 1], "discrete": [[1, 0, 0, 0, -1, 0, 0, 0, -1]]}},
        {"id": "decoy", "shape": "sphere", "radius": 0.05, "color": [230, 190, 40],
         "symmetry": "sphere"}]})";
    return new Catalog(LoadCatalog(path));
  }();
  return *catalog;
}

struct Fixture {
  ExperimentOptions experiment;
  ScalingSeriesPipelineOptions options;
  ScalingSeriesOptions search;
  ScalingSeriesModels models;
  std::vector<PoseModel> pose_models;
  std::vector<std::unique_ptr<const DistanceField>> fields;
  std::unique_ptr<Renderer> renderer;

  Fixture() {
    experiment.train.azimuth_step_deg = 20;  // 126 views per object; 60 feed the colour model
    models = TrainScalingSeriesModels(experiment, Objects(), options, 1);
    for (const ObjectModel& object : Objects().objects)
      pose_models.emplace_back(object, 5000, DeriveSeed(1, {"pose-model", object.id}));
    fields = BuildDistanceFields(pose_models, search, 1, "test.json");
    renderer = CreateOsmesaRenderer(experiment.camera, experiment.render);
  }
  RenderedView Render(size_t object, const Pose& cam_from_model) {
    RenderedView view;
    renderer->Render(Objects().objects[object], cam_from_model, experiment.lighting, &view);
    return view;
  }
  ScalingSeriesOutcome Run(const RenderedView& view, size_t object, uint64_t seed = 5) {
    return RunScalingSeriesPipeline(options, search, models, pose_models, fields, view, object,
                                    seed);
  }
};

Fixture& Shared() {
  static Fixture* fixture = new Fixture;
  return *fixture;
}

constexpr size_t kBattery = 0, kCup = 1, kDecoy = 2;

TEST(ScalingSeriesPipelineTest, NoiselessRendersAreWithinTwoMillimetresAndOneDegree) {
  Fixture& f = Shared();
  for (size_t object : {kBattery, kCup}) {
    for (const ViewPoint& vp : {ViewPoint{0.3, 0.5, 0.7, 0.1}, ViewPoint{2.2, 0.9, 0.9, -0.2}}) {
      const Pose truth = CamFromModelForView(vp);
      const ScalingSeriesOutcome outcome = f.Run(f.Render(object, truth), object);
      ASSERT_TRUE(outcome.cam_from_model.has_value()) << outcome.message;
      EXPECT_TRUE(outcome.accepted) << outcome.message;
      const Symmetry& symmetry = Objects().objects[object].symmetry;
      EXPECT_LT(RotationErrorDeg(*outcome.cam_from_model, truth, symmetry), 1.0);
      EXPECT_LT(TranslationErrorMm(*outcome.cam_from_model, truth, symmetry), 2.0);
      EXPECT_GT(outcome.inlier_fraction, 0.95);
    }
  }
}

TEST(ScalingSeriesPipelineTest, ValidationRejectsASameColouredLookAlike) {
  Fixture& f = Shared();
  // The decoy alone, searched as a battery: its colour passes, its shape must not.
  const RenderedView decoy = f.Render(kDecoy, CamFromModelForView(ViewPoint{0.3, 0.5, 0.7, 0}));
  const ScalingSeriesOutcome outcome = f.Run(decoy, kBattery);
  ASSERT_TRUE(outcome.cam_from_model.has_value()) << outcome.message;  // segmented
  EXPECT_FALSE(outcome.accepted);
  EXPECT_NE(outcome.message.find("validation"), std::string::npos) << outcome.message;
}

TEST(ScalingSeriesPipelineTest, SameColouredClutterBesideTheObjectIsNotChosen) {
  Fixture& f = Shared();
  const Pose truth = CamFromModelForView(ViewPoint{0.8, 0.6, 0.8, 0});
  RenderedView view = f.Render(kBattery, truth);
  ClutterOptions clutter_options;
  clutter_options.count = 2;
  clutter_options.shape = ClutterOptions::Shape::kBox;  // boxes a battery face could explain
  clutter_options.color = {230, 190, 40};
  PerturbationRecord record;
  Rng rng(2);
  Clutter(clutter_options).Apply(&view, &record, rng);
  ASSERT_GT(record.values.at("pixels"), 500);
  const ScalingSeriesOutcome outcome = f.Run(view, kBattery);
  ASSERT_TRUE(outcome.cam_from_model.has_value());
  EXPECT_TRUE(outcome.accepted) << outcome.message;
  const Symmetry& symmetry = Objects().objects[kBattery].symmetry;
  EXPECT_LT(TranslationErrorMm(*outcome.cam_from_model, truth, symmetry), 5.0);
  EXPECT_LT(RotationErrorDeg(*outcome.cam_from_model, truth, symmetry), 2.0);
}

TEST(ScalingSeriesPipelineTest, UnknownClassIsRecognisedAndTheSameSeedGivesTheSamePose) {
  Fixture& f = Shared();
  f.options.known_object = false;
  const RenderedView cup = f.Render(kCup, CamFromModelForView(ViewPoint{1.0, 0.7, 0.8, 0}));
  const ScalingSeriesOutcome a = f.Run(cup, kBattery, 9);  // true_object is ignored
  const ScalingSeriesOutcome b = f.Run(cup, kBattery, 9);
  f.options.known_object = true;
  ASSERT_FALSE(a.ranked.empty());
  EXPECT_EQ(a.ranked.front(), kCup);
  EXPECT_TRUE(a.accepted);
  ASSERT_TRUE(a.cam_from_model && b.cam_from_model);
  EXPECT_EQ(a.cam_from_model->ToMatrix(), b.cam_from_model->ToMatrix());
  EXPECT_EQ(a.ranked, b.ranked);
}

TEST(ScalingSeriesPipelineTest, ObjectNotInTheImageIsAFailureWithAMessage) {
  Fixture& f = Shared();
  // The cup's colour model on an image of the (yellow) battery: nothing is foreground.
  const RenderedView battery = f.Render(kBattery, CamFromModelForView(ViewPoint{0.3, 0.5, 0.7, 0}));
  const ScalingSeriesOutcome outcome = f.Run(battery, kCup);
  EXPECT_FALSE(outcome.cam_from_model.has_value());
  EXPECT_TRUE(outcome.ranked.empty());
  EXPECT_NE(outcome.message.find("no foreground component"), std::string::npos);
}

TEST(ScalingSeriesPipelineTest, AnOversizedDistanceGridIsABadInputNotAnOutOfMemory) {
  ScalingSeriesOptions search;
  search.field_cell_mm = 0.1;  // a 0.4 x 0.24 x 0.3 m grid at 0.1 mm: 3e10 nodes
  try {
    BuildDistanceFields(Shared().pose_models, search, 1, "big.json");
    ADD_FAILURE() << "built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big.json: pose.scaling_series.field_cell_mm: expected"),
              std::string::npos)
        << e.what();
  }
}

TEST(ScalingSeriesPipelineTest, WholeObjectObservationsAreRefusedAtLoad) {
  const std::string config =
      (std::filesystem::temp_directory_path() / "evalrun_ss_surface.json").string();
  std::ofstream(config) << R"({"name": "s", "dataset": ")" << EVALRUN_SOURCE_DIR
                        << R"(/datasets/spacebot.json", "train": {"sampler": "surface"},
    "descriptors": [{"type": "scaling_series"}]})";
  try {
    LoadExperiment(config, {});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("evalrun_ss_surface.json: train.sampler: expected "
                                         "rendered views"),
              std::string::npos)
        << e.what();
  }
}

// Through the runner: the pipeline row, and pose.initial "scaling_series" behind a descriptor
// (ESF recognises, the series finds the pose from the centroid, ICP refines).
TEST(ScalingSeriesPipelineTest, RunnerRowsAndTheInitialPoseOfADescriptor) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / "evalrun_scaling_series_run";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string config = (folder / "ss.json").string();
  std::ofstream(config) << R"({"name": "ss_run", "seed": 4, "dataset": ")" << EVALRUN_SOURCE_DIR
                        << R"(/datasets/spacebot.json",
    "train": {"sampler": "grid", "azimuth_step_deg": 30},
    "test": {"sampler": "random", "count": 3, "elevation_deg": [20, 50], "roll_deg": [0, 0],
             "distance_range": [0.6, 0.9]},
    "perturb": [{"type": "clutter", "count": 1, "color": [230, 190, 40]}],
    "descriptors": [{"type": "scaling_series"}, {"type": "esf"}],
    "pose": {"initial": "scaling_series", "refine": {"max_correspondence_mm": 40,
                                                     "max_iterations": 60}}})";
  const Experiment experiment = LoadExperiment(config, {});
  const Catalog catalog = LoadCatalog(experiment.dataset_path);
  RunSettings settings;
  settings.progress = false;
  settings.threads = 2;
  settings.cache_folder = (folder / "cache").string();
  const RunResult result = RunExperiment(experiment, catalog, settings);
  std::filesystem::remove_all(folder);
  ASSERT_EQ(result.rows.size(), 2u * 3 * 2);
  EXPECT_EQ(result.train[0].views, 2u * 60);  // the colour models' training images
  for (const TrialRow& row : result.rows) {
    EXPECT_EQ(row.status, TrialStatus::kOk)
        << row.descriptor << " " << row.object << ": " << row.message;
    EXPECT_TRUE(row.correct) << row.descriptor << " " << row.object;
    EXPECT_LT(row.rot_err_deg, 2.0)
        << row.descriptor << " " << row.object << " view " << row.view << " inliers "
        << row.inlier_fraction << " points " << row.points;
    EXPECT_LT(row.trans_err_mm, 3.0) << row.descriptor << " " << row.object;
  }
}

}  // namespace
}  // namespace evalrun
