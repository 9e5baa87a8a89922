// The image parts of a trial: the yaw geometry of the yaw vote, and a small CCH run with the
// window search and the yaw vote end to end (datasets/cch.json's banana and packet).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "dataset/catalog.h"
#include "descriptors/descriptor.h"
#include "geometry/view_sampling.h"
#include "runner/experiment.h"
#include "runner/image_trials.h"
#include "runner/run.h"

namespace evalrun {
namespace {

namespace fs = std::filesystem;

TEST(ImageTrialsTest, TurningToAYawIsTheViewFromThatAzimuth) {
  for (double elevation : {0.2, 0.6}) {
    const Pose from = CamFromModelForView(ViewPoint{0.4, elevation, 0.7, 0});
    const Pose to = CamFromModelForView(ViewPoint{2.5, elevation, 0.7, 0});
    EXPECT_NEAR(CameraYaw(from), 0.4, 1e-9);
    EXPECT_NEAR(CameraYaw(to), 2.5, 1e-9);
    const Pose turned = TurnedToYaw(from, 0.4, 2.5);
    EXPECT_LT((turned.rotation - to.rotation).norm(), 1e-9);
    EXPECT_LT((turned.translation - to.translation).norm(), 1e-9);
  }
}

// A 60 x 40 view: the object (red and blue columns) at 0.7 m in x 10..29, something else
// (colours `other`) at 1.5 m in x 30..49, nothing elsewhere.
RenderedView TwoDepthView(Rgb8 other_a, Rgb8 other_b) {
  RenderedView view;
  view.intrinsics.width = 60;
  view.intrinsics.height = 40;
  view.rgb.assign(60 * 40 * 3, 0);
  view.depth.assign(60 * 40, 0.0f);
  view.mask.assign(60 * 40, 0);
  for (int y = 5; y < 35; ++y)
    for (int x = 10; x < 50; ++x) {
      const size_t i = static_cast<size_t>(y) * 60 + x;
      const bool object = x < 30;
      const Rgb8 rgb =
          object ? (x % 2 ? Rgb8{220, 30, 30} : Rgb8{30, 40, 210}) : (x % 3 ? other_a : other_b);
      for (int c = 0; c < 3; ++c) view.rgb[3 * i + c] = rgb[c];
      view.depth[i] = object ? 0.7f : 1.5f;
      view.mask[i] = object ? 255 : 0;
    }
  return view;
}

TEST(DepthWindowTest, KeepsOnlyThePixelsAtTheObjectsDepth) {
  const auto cch = CreateDescriptor(nlohmann::json::parse(
      R"({"type": "cch", "colors": 2,
          "palettes": [{"object": "duo", "colours": [[220, 30, 30], [30, 40, 210]]}]})"));
  const RenderedView view = TwoDepthView({30, 40, 210}, {220, 30, 30});
  const RenderedView repainted = TwoDepthView({220, 30, 30}, {220, 30, 30});
  const PixelRect window{5, 55, 2, 38}, peak{12, 28, 10, 30};
  const auto cut = DepthWindowSignatureFor(*cch, view, window, peak, 0.1);
  ASSERT_TRUE(cut.has_value());
  // What stands 0.8 m behind is cut away, whatever its colours ...
  EXPECT_EQ(*cut, *DepthWindowSignatureFor(*cch, repainted, window, peak, 0.1));
  EXPECT_NE(WindowSignatureFor(*cch, view, window, "duo"),
            WindowSignatureFor(*cch, repainted, window, "duo"));
  // ... leaving the object's own pixels: the query its mask gives.
  Observation object;
  object.view = &view;
  object.id = "duo";
  EXPECT_EQ(*cut, cch->Compute(object).histograms.front());
  // A band wide enough takes the rest in again.
  EXPECT_NE(*cut, *DepthWindowSignatureFor(*cch, view, window, peak, 1.0));
  // A peak over no depth found no object: nothing to cut by.
  EXPECT_FALSE(DepthWindowSignatureFor(*cch, view, window, PixelRect{0, 8, 0, 4}, 0.1));
}

class CchRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / "evalrun_image_trials_test";
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

// 36 training yaws, 4 test views per object off the training yaws, clutter behind; the yaw
// vote on the object's mask pixels.
TEST_F(CchRunTest, WindowSearchAndYawVoteFillTheirColumns) {
  const fs::path config = folder_ / "cch.json";
  std::ofstream(config) << R"({"name": "cch_test", "seed": 2, "dataset": ")" << EVALRUN_SOURCE_DIR
                        << R"(/datasets/cch.json", "objects": ["banana", "packet"],
    "train": {"sampler": "grid", "first_elevation_deg": 20, "elevation_count": 1,
              "azimuth_step_deg": 10, "distance": 0.7},
    "test": {"sampler": "random", "count": 4, "azimuth_deg": [0, 360],
             "elevation_deg": [20, 20], "roll_deg": [0, 0], "distance_range": [0.7, 0.7]},
    "perturb": [{"type": "background"}],
    "descriptors": [{"type": "cch", "colors": 16}, {"type": "esf"}],
    "pose": {"initial": "yaw_vote", "refine": {"method": "none"}},
    "localisation": {"enabled": true, "yaw_query": "mask"}})";
  const Experiment experiment = LoadExperiment(config.string(), {});
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  RunSettings settings;
  settings.progress = false;
  settings.threads = 2;
  settings.cache_folder = (folder_ / "cache").string();
  const RunResult result = RunExperiment(experiment, catalog, settings);
  ASSERT_EQ(result.rows.size(), 2u * 4 * 2);
  int cch_rows = 0, located = 0, yaw_within_30 = 0;
  for (const TrialRow& row : result.rows) {
    if (row.descriptor == "esf") {
      // Not an image descriptor: no search; the yaw vote refuses it with a message.
      EXPECT_EQ(row.loc, -1);
      EXPECT_EQ(row.status, TrialStatus::kFailed);
      EXPECT_NE(row.message.find("yaw_vote needs a histogram-intersection"), std::string::npos)
          << row.message;
      continue;
    }
    ++cch_rows;
    EXPECT_EQ(row.status, TrialStatus::kOk) << row.message;
    EXPECT_TRUE(row.correct) << row.object << " as " << row.predicted_object;
    ASSERT_TRUE(row.loc == 0 || row.loc == 1);
    located += row.loc;
    if (row.loc == 1) {
      EXPECT_EQ(row.winnr, 1);
      EXPECT_GT(row.integrity, 0.4);
      EXPECT_GT(row.winsz, 0);
      EXPECT_LT(row.winsz, 0.2);
    }
    EXPECT_FALSE(std::isnan(row.yaw_confidence));
    ASSERT_FALSE(std::isnan(row.yaw_err_deg));
    yaw_within_30 += row.yaw_err_deg <= 30;
  }
  EXPECT_EQ(cch_rows, 8);
  EXPECT_EQ(located, 8);
  EXPECT_GE(yaw_within_30, 6);
}

}  // namespace
}  // namespace evalrun
