// pose.render_refine end to end, and the per-row "pose" override it is compared through: a
// round can whose label alone shows its turn about the axis, and a box whose prints alone tell
// it from its half-turned self. The training grid is coarse (30 degrees in azimuth), so the
// matched view is up to 15 degrees off and ICP, which sees only the geometry, keeps that error.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "dataset/catalog.h"
#include "runner/experiment.h"
#include "runner/run.h"
#include "util/error.h"

namespace evalrun {
namespace {

namespace fs = std::filesystem;

class RenderRefineRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              (std::string("evalrun_render_refine_") +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string Config(const std::string& descriptors, const std::string& extra = "") {
    const fs::path path = folder_ / "refine.json";
    std::ofstream(path) << R"({"name": "render_refine_test", "seed": 3, "dataset": ")"
                        << EVALRUN_SOURCE_DIR << R"(/datasets/household.json",
      "objects": ["cola_can", "teabox_green"],
      "train": {"sampler": "grid", "azimuth_step_deg": 30, "elevation_count": 3},
      "test": {"sampler": "random", "count": 6, "elevation_deg": [20, 50], "roll_deg": [-10, 10],
               "distance_range": [0.7, 0.8]},
      "pose": {"initial": "centroid"},)"
                        << extra << R"("descriptors": )" << descriptors << "}";
    return path.string();
  }
  fs::path folder_;
};

TEST_F(RenderRefineRunTest, RenderRefineFixesWhatOnlyColourShows) {
  const Experiment experiment = LoadExperiment(Config(R"([{"type": "vcsh", "label": "icp"},
                 {"type": "vcsh", "label": "rendered",
                  "pose": {"render_refine": {"enabled": true}}}])"),
                                               {});
  ASSERT_EQ(experiment.descriptors.size(), 2u);
  EXPECT_FALSE(experiment.descriptors[0].pose.render_refine.enabled);
  EXPECT_TRUE(experiment.descriptors[1].pose.render_refine.enabled);
  // The override merges key by key: the experiment's initial pose stays.
  EXPECT_EQ(experiment.descriptors[1].pose.initial, InitialPoseMethod::kCentroid);
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  RunSettings settings;
  settings.progress = false;
  settings.threads = 2;
  const RunResult result = RunExperiment(experiment, catalog, settings);
  ASSERT_EQ(result.rows.size(), 2u * 2 * 6);
  std::map<std::string, int> posed, recognised;
  std::map<std::string, double> worst_rotation;
  for (const TrialRow& row : result.rows) {
    EXPECT_EQ(row.status, TrialStatus::kOk)
        << row.descriptor << " " << row.object << ": " << row.message;
    if (!row.correct) continue;
    ++recognised[row.descriptor];
    posed[row.descriptor] += row.pose_ok ? 1 : 0;
    worst_rotation[row.descriptor] = std::max(worst_rotation[row.descriptor], row.rot_err_deg);
    // The search's score is recorded even with verify.render_compare off.
    if (row.descriptor == "rendered") {
      EXPECT_GT(row.render_score, 0.9) << row.object;
    }
  }
  EXPECT_EQ(recognised["icp"], 12);
  EXPECT_EQ(recognised["rendered"], 12);
  // Measured (seed 3): ICP alone leaves the cans' label turn, the search finds it.
  EXPECT_LT(posed["icp"], 12);
  EXPECT_EQ(posed["rendered"], 12) << "worst rotation error " << worst_rotation["rendered"];
  EXPECT_LT(worst_rotation["rendered"], 3.0);
}

// A test view down-sampled by a perturbation no longer matches the camera the hypotheses are
// rendered with: every row fails with the reason, the run goes on.
TEST_F(RenderRefineRunTest, ADownSampledViewFailsItsRowsNamingWhy) {
  const Experiment experiment =
      LoadExperiment(Config(R"([{"type": "vcsh", "pose": {"render_refine": {"enabled": true}}}])",
                            R"("perturb": [{"type": "resolution", "factor": 2}],)"),
                     {"test.count=1"});
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  RunSettings settings;
  settings.progress = false;
  const RunResult result = RunExperiment(experiment, catalog, settings);
  ASSERT_EQ(result.rows.size(), 2u);
  for (const TrialRow& row : result.rows) {
    EXPECT_EQ(row.status, TrialStatus::kFailed);
    EXPECT_NE(row.message.find("render-and-compare needs the test view from the camera (640x480 "
                               "pixels, fx 525), found 320x240 pixels, fx 262.5"),
              std::string::npos)
        << row.message;
  }
}

TEST_F(RenderRefineRunTest, ARowCannotChangeWhatEveryRowShares) {
  try {
    LoadExperiment(Config(R"([{"type": "vcsh", "pose": {"model_points": 100}}])"), {});
    ADD_FAILURE() << "a row's model_points accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("refine.json"), std::string::npos) << message;
    EXPECT_NE(message.find("descriptors[0].pose.model_points"), std::string::npos) << message;
  }
  try {
    LoadExperiment(Config(R"([{"type": "vcsh", "pose": {"render_refine": {"max_renders": 0}}}])"),
                   {});
    ADD_FAILURE() << "max_renders 0 accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("descriptors[0].pose.render_refine.max_renders"), std::string::npos)
        << message;
  }
}

}  // namespace
}  // namespace evalrun
