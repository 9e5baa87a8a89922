// Whole-pipeline checks on the VOSCH paper's 49 primitives (7 shapes x 7 colours): what a
// shape-only descriptor can and cannot do, measured by a real run of the runner.

#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "dataset/catalog.h"
#include "runner/experiment.h"
#include "runner/run.h"
#include "util/files.h"

namespace evalrun {
namespace {

std::string ShapeOf(const std::string& id) { return id.substr(0, id.rfind('_')); }

// ESF and GRSD see only geometry: on clean views of primitives49 they recognise the shape but
// pick the colour by chance, so the object (shape and colour) is right about 1 time in 7.
TEST(ColourBlindTest, EsfAndGrsdGetTheShapeButNotTheColour) {
  const std::string folder =
      (std::filesystem::temp_directory_path() / "evalrun_colour_blind").string();
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string config = folder + "/config.json";
  WriteFileAtomic(config, R"({
    "name": "colour_blind",
    "seed": 7,
    "dataset": ")" + std::string(EVALRUN_SOURCE_DIR) +
                              R"(/datasets/primitives49.json",
    "train": {"sampler": "grid", "azimuth_step_deg": 60},
    "test": {"sampler": "random", "count": 3, "elevation_deg": [15, 65],
             "distance_range": [0.7, 0.9]},
    "descriptors": [{"type": "esf"}, {"type": "grsd"}],
    "pose": {"refine": {"method": "none"}}
  })");
  const Experiment experiment = LoadExperiment(config, {});
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  ASSERT_EQ(catalog.objects.size(), 49u);
  RunSettings settings;
  settings.progress = false;
  const RunResult result = RunExperiment(experiment, catalog, settings);
  std::filesystem::remove_all(folder);

  std::map<std::string, int> trials, right_object, right_shape;
  for (const TrialRow& row : result.rows) {
    ASSERT_EQ(row.status, TrialStatus::kOk) << row.object << "/" << row.view << ": " << row.message;
    ++trials[row.descriptor];
    right_object[row.descriptor] += row.correct;
    right_shape[row.descriptor] += ShapeOf(row.predicted_object) == ShapeOf(row.object);
  }
  for (const std::string descriptor : {"esf", "grsd"}) {
    ASSERT_EQ(trials[descriptor], 49 * 3) << descriptor;
    const double object_rate = double(right_object[descriptor]) / trials[descriptor];
    const double shape_rate = double(right_shape[descriptor]) / trials[descriptor];
    // 1/7 = 0.143 by chance; 147 trials give a standard deviation of 0.029 around it.
    EXPECT_LE(object_rate, 1.0 / 7 + 0.1) << descriptor;
    EXPECT_GE(shape_rate, 0.9) << descriptor;
    std::printf("%s: object %.3f, shape %.3f\n", descriptor.c_str(), object_rate, shape_rate);
  }
}

}  // namespace
}  // namespace evalrun
