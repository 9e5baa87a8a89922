#include "metrics/score.h"

#include <random>

#include <gtest/gtest.h>

#include "config/document.h"
#include "config/fields.h"
#include "geometry/test_shapes.h"
#include "metrics/aggregate.h"
#include "util/error.h"

namespace evalrun {
namespace {

using test::CylinderSurface;
using test::RandomBox;
using test::RandomPose;
using test::Rot;

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

template <typename T>
T Read(const std::string& json) {
  Document document;
  document.path = "experiment.json";
  document.root = nlohmann::json::parse(json);
  return ReadOptions<T>(document);
}

std::string ErrorOf(const std::string& json) {
  try {
    Read<MetricsOptions>(json);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SuccessTest, ThresholdsFromOptions) {
  const MetricsOptions defaults = Read<MetricsOptions>("{}");
  EXPECT_EQ(defaults.success.max_rot_err_deg, 5.0);
  EXPECT_EQ(defaults.success.max_trans_err_mm, 20.0);
  EXPECT_EQ(defaults.success.max_add_diameter_fraction, 0.0);
  const MetricsOptions options = Read<MetricsOptions>(
      R"({"success": {"max_rot_err_deg": 10, "max_trans_err_mm": 50,
                      "max_add_diameter_fraction": 0.1}, "top_k": 3})");
  EXPECT_EQ(options.success.max_rot_err_deg, 10.0);
  EXPECT_EQ(options.success.max_trans_err_mm, 50.0);
  EXPECT_EQ(options.success.max_add_diameter_fraction, 0.1);
  EXPECT_EQ(options.top_k, 3);
  EXPECT_EQ(WriteOptions(options)["success"]["max_trans_err_mm"], 50.0);

  EXPECT_EQ(ErrorOf(R"({"success": {"max_rot_err_deg": -1}})"),
            "experiment.json: success.max_rot_err_deg: expected a value in [0, 180], found -1");
  EXPECT_NE(ErrorOf(R"({"success": {"rot_deg": 5}})").find("success.rot_deg: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"top_k": 0})").find("top_k: expected a value in [1, 1000]"),
            std::string::npos);

  // The thresholds decide: 5 degrees and 2 cm are inclusive bounds.
  PoseErrors errors;
  errors.rot_err_deg = 5.0;
  errors.trans_err_mm = 20.0;
  errors.add_or_adds_mm = 5.0;
  EXPECT_TRUE(PoseSucceeded(true, errors, 0.1, defaults.success));
  EXPECT_FALSE(PoseSucceeded(false, errors, 0.1, defaults.success));
  errors.rot_err_deg = 5.01;
  EXPECT_FALSE(PoseSucceeded(true, errors, 0.1, defaults.success));
  EXPECT_TRUE(PoseSucceeded(true, errors, 0.1, options.success));
  errors.trans_err_mm = 20.5;
  EXPECT_FALSE(PoseSucceeded(true, errors, 0.1, defaults.success));
  // The ADD criterion, when enabled: at most 10 % of a 10 cm diameter; NaN (no points) fails.
  errors.add_or_adds_mm = 10.0;
  EXPECT_TRUE(PoseSucceeded(true, errors, 0.1, options.success));
  errors.add_or_adds_mm = 10.1;
  EXPECT_FALSE(PoseSucceeded(true, errors, 0.1, options.success));
  errors.add_or_adds_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(PoseSucceeded(true, errors, 0.1, options.success));
  // A degenerate estimate is never a success.
  errors.rot_err_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(PoseSucceeded(true, errors, 0.1, SuccessThresholds{}));
}

TEST(ScorePoseTest, AddOrAddSFollowsTheSymmetry) {
  const auto points = CylinderSurface(0.03, 0.06, 13, 72);
  Symmetry cylinder = Symmetry::Continuous(kZ);
  cylinder.rotations = {Rot(180, kX)};
  const MetricModel symmetric(points, cylinder), rigid(points, Symmetry::None());
  const Pose gt(Rot(40, Eigen::Vector3d(1, 1, 0)), Eigen::Vector3d(0, 0, 0.8));
  const Pose est(gt.rotation * Rot(50, kZ), gt.translation);
  const PoseErrors s = ScorePose(est, gt, symmetric), r = ScorePose(est, gt, rigid);
  EXPECT_LT(s.rot_err_deg, 1e-6);
  EXPECT_NEAR(r.rot_err_deg, 50.0, 1e-9);
  EXPECT_EQ(s.add_mm, r.add_mm);
  EXPECT_EQ(s.adds_mm, r.adds_mm);
  EXPECT_EQ(s.add_or_adds_mm, s.adds_mm);
  EXPECT_EQ(r.add_or_adds_mm, r.add_mm);
  EXPECT_LT(s.adds_mm, 1e-6);  // 50 degrees is 10 sample steps of 5
  const MetricModel no_points(std::vector<Eigen::Vector3f>(), cylinder);
  const PoseErrors n = ScorePose(est, gt, no_points);
  EXPECT_LT(n.rot_err_deg, 1e-6);
  EXPECT_TRUE(std::isnan(n.add_mm));
  EXPECT_TRUE(std::isnan(n.add_or_adds_mm));
}

// bop_toolkit's rule: the ground truth fed as the prediction scores 100 % and zero error.
TEST(ScoreTrialTest, GroundTruthAsPredictionScoresFullMarks) {
  std::mt19937 rng(11);
  Symmetry cylinder = Symmetry::Continuous(kZ);
  cylinder.rotations = {Rot(180, kX)};
  cylinder.origin = Eigen::Vector3d(0, 0, 0.02);
  Symmetry ball = Symmetry::Sphere();
  ball.origin = Eigen::Vector3d(0.01, 0, 0);
  const std::vector<std::pair<std::string, MetricModel>> objects{
      {"box",
       MetricModel(RandomBox(2000, Eigen::Vector3d(0.05, 0.03, 0.02), &rng), Symmetry::None())},
      {"cylinder", MetricModel(CylinderSurface(0.03, 0.06, 13, 72), cylinder)},
      {"cube",
       MetricModel(RandomBox(2000, Eigen::Vector3d(0.04, 0.04, 0.04), &rng), Symmetry::Cube())},
      {"ball", MetricModel(RandomBox(500, Eigen::Vector3d(0.02, 0.02, 0.02), &rng), ball)}};
  SuccessThresholds strict;
  strict.max_rot_err_deg = 1e-6;
  strict.max_trans_err_mm = 1e-6;
  strict.max_add_diameter_fraction = 1e-6;
  std::vector<TrialScore> trials;
  for (int view = 0; view < 25; ++view) {
    for (const auto& [id, model] : objects) {
      const Pose gt = RandomPose(&rng);
      trials.push_back(ScoreTrial(id, {id, "other"}, gt, gt, model, strict));
      const TrialScore& t = trials.back();
      EXPECT_TRUE(t.correct);
      EXPECT_EQ(t.rank, 1);
      EXPECT_TRUE(t.pose_ok) << id;
      ASSERT_TRUE(t.errors);
      EXPECT_LT(t.errors->rot_err_deg, 1e-9);
      EXPECT_EQ(t.errors->trans_err_mm, 0.0);
      EXPECT_LT(t.errors->add_mm, 1e-9);
      EXPECT_LT(t.errors->adds_mm, 1e-9);
    }
  }
  const RowSummary row = AggregateTrials(trials, 2);
  EXPECT_EQ(row.n_trials, 100u);
  EXPECT_EQ(row.n_failed, 0u);
  EXPECT_EQ(row.recognition_rate, 1.0);
  EXPECT_EQ(row.pose_success_rate, 1.0);
  EXPECT_EQ(row.top_k_rates, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(row.n_pose_scored, 100u);
  EXPECT_LT(row.rot_err_deg.max, 1e-9);
  EXPECT_EQ(row.trans_err_mm.max, 0.0);
  EXPECT_LT(row.add_mm.max, 1e-9);
  EXPECT_LT(row.adds_mm.max, 1e-9);
}

TEST(ScoreTrialTest, WrongObjectOrNoPoseIsNoSuccess) {
  const MetricModel model(CylinderSurface(0.03, 0.06, 5, 36), Symmetry::None());
  const Pose gt(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
  const TrialScore wrong = ScoreTrial("mug", {"bowl", "mug"}, gt, gt, model, {});
  EXPECT_FALSE(wrong.correct);
  EXPECT_EQ(wrong.rank, 2);
  EXPECT_FALSE(wrong.pose_ok);
  ASSERT_TRUE(wrong.errors);  // still measured, for trials.csv
  const TrialScore no_pose = ScoreTrial("mug", {"mug"}, std::nullopt, gt, model, {});
  EXPECT_TRUE(no_pose.correct);
  EXPECT_FALSE(no_pose.errors);
  EXPECT_FALSE(no_pose.pose_ok);
  EXPECT_TRUE(FailedTrial().failed);
  EXPECT_FALSE(FailedTrial().correct);
}

}  // namespace
}  // namespace evalrun
