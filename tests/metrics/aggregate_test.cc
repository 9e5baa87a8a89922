#include "metrics/aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace evalrun {
namespace {

TEST(SummarizeTest, EvenCountByHand) {
  const ErrorStats s = Summarize({4, 1, 3, 2});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);                  // (2 + 3) / 2
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));  // (1 + 4 + 9 + 16) / 4
  EXPECT_DOUBLE_EQ(s.p95, 3.85);                    // position 2.85: 3 + 0.85 (4 - 3)
  EXPECT_EQ(s.max, 4.0);
}

TEST(SummarizeTest, OddCountSingleAndEmpty) {
  const ErrorStats odd = Summarize({10, 0, 2, 7, 1});
  EXPECT_DOUBLE_EQ(odd.mean, 4.0);
  EXPECT_EQ(odd.median, 2.0);
  EXPECT_DOUBLE_EQ(odd.rmse, std::sqrt(154.0 / 5.0));
  EXPECT_DOUBLE_EQ(odd.p95, 7.0 + 0.8 * 3.0);  // position 3.8
  const ErrorStats one = Summarize({3});
  EXPECT_EQ(one.mean, 3.0);
  EXPECT_EQ(one.median, 3.0);
  EXPECT_EQ(one.rmse, 3.0);
  EXPECT_EQ(one.p95, 3.0);
  const ErrorStats none = Summarize({});
  EXPECT_EQ(none.count, 0u);
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_TRUE(std::isnan(none.median));
  EXPECT_TRUE(std::isnan(none.p95));
  EXPECT_THROW(Summarize({1, std::nan(""), 2}), std::logic_error);
}

TEST(SummarizeTest, IndependentOfInputOrderToTheLastBit) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> d(0.0, 3.0);  // wide range: summation order would show
  std::vector<double> values(1001);
  for (double& v : values) v = d(rng);
  const ErrorStats reference = Summarize(values);
  for (int i = 0; i < 5; ++i) {
    std::shuffle(values.begin(), values.end(), rng);
    const ErrorStats s = Summarize(values);
    EXPECT_EQ(s.mean, reference.mean);
    EXPECT_EQ(s.rmse, reference.rmse);
    EXPECT_EQ(s.median, reference.median);
    EXPECT_EQ(s.p95, reference.p95);
  }
}

TrialScore Trial(int rank, bool pose_ok, double rot, double trans, double add = 1.0) {
  TrialScore t;
  t.rank = rank;
  t.correct = rank == 1;
  t.pose_ok = pose_ok;
  PoseErrors e;
  e.rot_err_deg = rot;
  e.trans_err_mm = trans;
  e.add_mm = e.adds_mm = e.add_or_adds_mm = add;
  t.errors = e;
  return t;
}

TEST(AggregateTest, CountsRatesAndErrorsByHand) {
  std::vector<TrialScore> trials{
      Trial(1, true, 1.0, 2.0),
      Trial(1, true, 3.0, 4.0),
      Trial(1, false, 10.0, 30.0, std::nan("")),  // no model points: ADD unmeasured
      Trial(1, false, 2.0, 6.0),
      Trial(2, false, 90.0, 500.0),  // wrong object: its errors are not aggregated
      Trial(0, false, 45.0, 100.0),
      FailedTrial(),
      FailedTrial(),
  };
  TrialScore no_pose;  // recognised, pose stage off
  no_pose.rank = 1;
  no_pose.correct = true;
  trials.push_back(no_pose);
  trials.push_back(Trial(3, false, 1.0, 1.0));

  const RowSummary row = AggregateTrials(trials, 3);
  EXPECT_EQ(row.n_trials, 10u);
  EXPECT_EQ(row.n_failed, 2u);
  EXPECT_EQ(row.n_correct, 5u);
  EXPECT_EQ(row.n_pose_ok, 2u);
  EXPECT_EQ(row.n_pose_scored, 4u);
  EXPECT_DOUBLE_EQ(row.recognition_rate, 0.5);
  EXPECT_DOUBLE_EQ(row.pose_success_rate, 0.2);
  EXPECT_DOUBLE_EQ(row.pose_success_rate_of_correct, 0.4);
  ASSERT_EQ(row.top_k_rates.size(), 3u);
  EXPECT_DOUBLE_EQ(row.top_k_rates[0], 0.5);
  EXPECT_DOUBLE_EQ(row.top_k_rates[1], 0.6);
  EXPECT_DOUBLE_EQ(row.top_k_rates[2], 0.7);
  // Rotation errors 1, 3, 10, 2; translation errors 2, 4, 30, 6.
  EXPECT_EQ(row.rot_err_deg.count, 4u);
  EXPECT_DOUBLE_EQ(row.rot_err_deg.mean, 4.0);
  EXPECT_DOUBLE_EQ(row.rot_err_deg.median, 2.5);
  EXPECT_DOUBLE_EQ(row.rot_err_deg.rmse, std::sqrt(114.0 / 4.0));
  EXPECT_DOUBLE_EQ(row.trans_err_mm.mean, 10.5);
  EXPECT_DOUBLE_EQ(row.trans_err_mm.median, 5.0);
  EXPECT_DOUBLE_EQ(row.trans_err_mm.rmse, std::sqrt(956.0 / 4.0));
  EXPECT_EQ(row.add_mm.count, 3u);

  // Any order of the trials gives the same row.
  std::mt19937 rng(5);
  std::shuffle(trials.begin(), trials.end(), rng);
  const RowSummary shuffled = AggregateTrials(trials, 3);
  EXPECT_EQ(shuffled.rot_err_deg.mean, row.rot_err_deg.mean);
  EXPECT_EQ(shuffled.trans_err_mm.rmse, row.trans_err_mm.rmse);
  EXPECT_EQ(shuffled.top_k_rates, row.top_k_rates);
}

TEST(AggregateTest, EmptyRowIsNaNNotAnError) {
  const RowSummary row = AggregateTrials({});
  EXPECT_EQ(row.n_trials, 0u);
  EXPECT_TRUE(std::isnan(row.recognition_rate));
  EXPECT_TRUE(std::isnan(row.pose_success_rate));
  EXPECT_EQ(row.rot_err_deg.count, 0u);
  const RowSummary failed = AggregateTrials({FailedTrial()});
  EXPECT_EQ(failed.recognition_rate, 0.0);
  EXPECT_TRUE(std::isnan(failed.pose_success_rate_of_correct));
}

}  // namespace
}  // namespace evalrun

namespace evalrun {
namespace {

// BOP's thresholds as np.arange makes them, and recalls counted strictly below each.
TEST(BopAverageRecallTest, ThresholdsAndStrictRecallByHand) {
  const std::vector<double>& mssd = BopMssdThresholds();
  ASSERT_EQ(mssd.size(), 10u);
  EXPECT_EQ(mssd[2], 0.05 + 2 * 0.05);  // 0.15000000000000002, as numpy's arange
  EXPECT_EQ(BopMspdThresholds().back(), 50);
  // Four instances: errors 0.05 (not below 0.05: strict), 0.12, 0.5 (never below), unmeasured.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> errors = {0.05, 0.12, 0.5, nan};
  // Recall at 0.05: 0; 0.10: 1/4; 0.15 .. 0.50: 2/4 (eight thresholds).
  EXPECT_NEAR(BopAverageRecall(errors, 4, mssd), (0 + 0.25 + 8 * 0.5) / 10, 1e-12);
  // A fifth instance without any estimate only adds to the denominator.
  EXPECT_NEAR(BopAverageRecall(errors, 5, mssd), (0 + 0.2 + 8 * 0.4) / 10, 1e-12);
  EXPECT_EQ(BopAverageRecall({}, 3, mssd), 0.0);              // nothing estimated: nothing recalled
  EXPECT_TRUE(std::isnan(BopAverageRecall({nan}, 3, mssd)));  // nothing could be measured
  EXPECT_TRUE(std::isnan(BopAverageRecall({}, 0, mssd)));
}

TEST(BopAverageRecallTest, RowsCountOnlyTheRightObjectsPoses) {
  std::vector<TrialScore> trials(4);
  for (TrialScore& t : trials) {
    t.rank = 1;
    t.correct = true;
    t.errors = PoseErrors{};
    t.errors->bop_mssd = 0.01;
    t.errors->bop_mspd = 1;
  }
  trials[1].correct = false;  // a wrong object's pose: no estimate of this instance
  trials[1].rank = 2;
  trials[2] = FailedTrial();
  const RowSummary row = AggregateTrials(trials);
  EXPECT_NEAR(row.bop_ar_mssd, 0.5, 1e-12);
  EXPECT_NEAR(row.bop_ar_mspd, 0.5, 1e-12);
  // A capture without the object is no instance: it leaves the denominator.
  trials.push_back(TrialScore{});
  trials.back().instance = false;
  trials.back().correct = true;
  EXPECT_NEAR(AggregateTrials(trials).bop_ar_mssd, 0.5, 1e-12);
  // No pose measured at all (recognition scored alone): no recall, not 0.
  std::vector<TrialScore> recognised(3);
  for (TrialScore& t : recognised) t.correct = true, t.rank = 1;
  EXPECT_TRUE(std::isnan(AggregateTrials(recognised).bop_ar_mssd));
  // A measured MSSD without a camera: AR_MSSD, but no AR_MSPD.
  recognised[0].errors = PoseErrors{};
  recognised[0].errors->bop_mssd = 0.01;
  EXPECT_NEAR(AggregateTrials(recognised).bop_ar_mssd, 1.0 / 3, 1e-12);
  EXPECT_TRUE(std::isnan(AggregateTrials(recognised).bop_ar_mspd));
}

}  // namespace
}  // namespace evalrun
