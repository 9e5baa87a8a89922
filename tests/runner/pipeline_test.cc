// The pipeline seam: which pipeline a descriptors[] entry runs in, and the one scoring every
// outcome goes through.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "config/document.h"
#include "descriptors/descriptor.h"
#include "runner/pipeline.h"
#include "runner/scoring.h"

namespace evalrun {
namespace {

TEST(PipelineRegistryTest, EveryDescriptorTypeRunsInADescriptorPipeline) {
  for (const std::string& type : DescriptorNames()) {
    const auto descriptor = CreateDescriptor({{"type", type}});
    const std::string pipeline = SelectPipeline(*descriptor);
    const bool searches = type == "cch" || type == "xy_histogram";
    EXPECT_EQ(pipeline, searches ? "image_search" : "descriptor") << type;
    EXPECT_EQ(descriptor->image_search() != nullptr, searches) << type;
    ASSERT_NE(FindPipeline(pipeline), nullptr) << pipeline;
  }
}

TEST(PipelineRegistryTest, NamesAreUniqueAndEntryTypesSelectTheirPipeline) {
  std::vector<std::string> names;
  for (const PipelineRegistration& registration : Pipelines()) {
    EXPECT_EQ(std::count(names.begin(), names.end(), registration.name), 0) << registration.name;
    names.push_back(registration.name);
    ASSERT_TRUE(registration.create) << registration.name;
    if (registration.entry_type.empty()) continue;
    EXPECT_EQ(FindPipelineByEntryType(registration.entry_type), &registration);
    // An entry type is not also a descriptor type: one name, one meaning.
    const std::vector<std::string> descriptors = DescriptorNames();
    EXPECT_EQ(std::count(descriptors.begin(), descriptors.end(), registration.entry_type), 0);
    EXPECT_FALSE(registration.option_docs("descriptors." + registration.entry_type).empty());
  }
  EXPECT_EQ(FindPipeline("no_such_pipeline"), nullptr);
  EXPECT_EQ(FindPipelineByEntryType("esf"), nullptr);
  ASSERT_NE(FindPipelineByEntryType("scaling_series"), nullptr);
  const nlohmann::json options = FindPipelineByEntryType("scaling_series")
                                     ->read_options(Document{}, {{"type", "scaling_series"}}, "d");
  EXPECT_EQ(options.at("type"), "scaling_series");
  EXPECT_TRUE(options.contains("known_object"));  // resolved: defaults filled in
}

// ScoreOutcome is the one place outcomes meet the truth.
class ScoreOutcomeTest : public ::testing::Test {
 protected:
  ScoreOutcomeTest() {
    for (const char* id : {"cube", "sphere"}) {
      ObjectModel object;
      object.id = id;
      catalog_.objects.push_back(object);
      models_.metric.emplace_back(std::vector<Eigen::Vector3f>{{0.05f, 0, 0}, {-0.05f, 0, 0}},
                                  Symmetry{});
    }
    base_.trial = 7;
    base_.descriptor = "esf";
    base_.object = "cube";
  }
  TrialOutcome Outcome(TrialStatus status, const Pose& pose) const {
    TrialOutcome outcome;
    outcome.status = status;
    outcome.hypotheses = {{1, 0.4}, {0, 0.5}};  // sphere first, the cube second
    outcome.cam_from_model = pose;
    outcome.inlier_fraction = 0.25;
    outcome.feature_ms = 3;
    return outcome;
  }

  Catalog catalog_;
  ObjectModels models_;
  TrialRow base_;
  const Pose truth_{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.7)};
  const Pose off_{Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                  Eigen::Vector3d(0.01, 0, 0.7)};
};

TEST_F(ScoreOutcomeTest, AStandingOutcomeIsScoredAgainstTheTruth) {
  const TrialRow row = ScoreOutcome(base_, Outcome(TrialStatus::kOk, off_), {0, truth_}, nullptr,
                                    catalog_, models_, SuccessThresholds{});
  EXPECT_EQ(row.predicted_object, "sphere");
  EXPECT_EQ(row.rank, 2);
  EXPECT_FALSE(row.correct);
  EXPECT_FALSE(row.pose_ok);  // the wrong object
  EXPECT_NEAR(row.trans_err_mm, 10, 1e-6);
  EXPECT_NEAR(row.rot_err_deg, 0.1 * 180 / M_PI, 1e-6);
  EXPECT_EQ(row.match_distance, 0.4);
  EXPECT_EQ(row.inlier_fraction, 0.25);
  EXPECT_EQ(row.t_feature_ms, 3);
  EXPECT_EQ(row.est_pose.size(), 12u);
  EXPECT_EQ(row.trial, 7);  // the test case's columns stay
}

TEST_F(ScoreOutcomeTest, RejectedKeepsWhatItFoundUnscored) {
  const TrialRow row = ScoreOutcome(base_, Outcome(TrialStatus::kRejected, truth_), {0, truth_},
                                    nullptr, catalog_, models_, SuccessThresholds{});
  EXPECT_EQ(row.status, TrialStatus::kRejected);
  EXPECT_EQ(row.predicted_object, "sphere");
  EXPECT_EQ(row.est_pose.size(), 12u);
  EXPECT_EQ(row.rank, 0);
  EXPECT_TRUE(std::isnan(row.rot_err_deg));
}

TEST_F(ScoreOutcomeTest, WithoutATruePoseOnlyTheRecognitionIsScored) {
  TrialOutcome outcome = Outcome(TrialStatus::kOk, off_);
  outcome.hypotheses = {{0, 0.1}};
  const TrialRow row = ScoreOutcome(base_, outcome, {0, std::nullopt}, nullptr, catalog_, models_,
                                    SuccessThresholds{});
  EXPECT_EQ(row.rank, 1);
  EXPECT_TRUE(row.correct);
  EXPECT_TRUE(std::isnan(row.rot_err_deg));
  const TrialRow unknown = ScoreOutcome(base_, outcome, {TrialInput::kNoObject, std::nullopt},
                                        nullptr, catalog_, models_, SuccessThresholds{});
  EXPECT_EQ(unknown.rank, 0);
  EXPECT_FALSE(unknown.correct);
  EXPECT_EQ(unknown.predicted_object, "cube");
}

}  // namespace
}  // namespace evalrun
