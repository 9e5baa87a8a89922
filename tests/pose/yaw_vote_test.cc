// Yaw voting (Ekvall, Hoffmann, Kragic 2003, sec. IV-B) on synthetic match values.

#include "pose/yaw_vote.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace evalrun {
namespace {

constexpr double kDegree = M_PI / 180;

// N training yaws evenly over the circle, starting at `offset_deg`.
std::vector<double> TrainingYaws(int n, double offset_deg = 0) {
  std::vector<double> yaws;
  for (int i = 0; i < n; ++i) yaws.push_back((offset_deg + 360.0 * i / n) * kDegree);
  return yaws;
}

// Match values peaked at `truth` like the paper's Fig. 5: mu = base + amplitude * a smooth bump
// of angular width `width_deg`, plus uniform noise of `noise` (seeded).
std::vector<double> SyntheticMatches(const std::vector<double>& yaws, double truth,
                                     double width_deg, double noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, noise);
  std::vector<double> mu;
  for (double alpha : yaws) {
    const double d = YawDifferenceRad(alpha, truth) / (width_deg * kDegree);
    mu.push_back(0.2 + 0.5 * std::exp(-0.5 * d * d) + (noise > 0 ? u(rng) : 0.0));
  }
  return mu;
}

TEST(YawVote, RecoversAKnownYawBetweenTrainingImages) {
  const std::vector<double> yaws = TrainingYaws(70);  // the paper's 70, 5.14 degrees apart
  for (double truth_deg : {0.0, 37.0, 181.3, 359.0}) {
    const std::vector<double> mu = SyntheticMatches(yaws, truth_deg * kDegree, 15, 0, 1);
    const YawEstimate e = EstimateYaw(mu, yaws);
    EXPECT_LT(YawDifferenceRad(e.best.yaw_rad, truth_deg * kDegree), 0.5 * kDegree) << truth_deg;
    EXPECT_GE(e.best.yaw_rad, 0);
    EXPECT_LT(e.best.yaw_rad, 2 * M_PI);
    EXPECT_FALSE(e.second.has_value()) << "one bump, one mode";
    EXPECT_TRUE(std::isinf(e.confidence));
  }
}

TEST(YawVote, SigmaZeroIsWinnerTakesAll) {
  const std::vector<double> yaws = TrainingYaws(12, 3);
  std::vector<double> mu(12, 0.1);
  mu[4] = 0.9;  // yaw 123 degrees
  mu[5] = 0.8;
  mu[10] = 0.5;  // a second mode at 303 degrees
  YawVoteOptions wta;
  wta.sigma_deg = 0;
  const YawEstimate e = EstimateYaw(mu, yaws, wta);
  EXPECT_DOUBLE_EQ(e.best.yaw_rad, yaws[4]);
  EXPECT_DOUBLE_EQ(e.best.value, 0.9);
  ASSERT_TRUE(e.second.has_value());
  EXPECT_DOUBLE_EQ(e.second->yaw_rad, yaws[10]);
  EXPECT_DOUBLE_EQ(e.second->value, 0.5);
  // mu_avg over all twelve match values.
  double mean = 0;
  for (double m : mu) mean += m;
  mean /= 12;
  EXPECT_DOUBLE_EQ(e.mean, mean);
  EXPECT_DOUBLE_EQ(e.confidence, (0.9 - mean) / (0.5 - mean));

  // On random match values too: always the argmax's yaw, the first of equals.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const std::vector<double> many = TrainingYaws(70);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> m(70);
    for (double& v : m) v = std::floor(u(rng) * 20) / 20;  // ties happen
    size_t best = 0;
    for (size_t i = 1; i < m.size(); ++i)
      if (m[i] > m[best]) best = i;
    EXPECT_DOUBLE_EQ(EstimateYaw(m, many, wta).best.yaw_rad, many[best]);
  }
}

TEST(YawVote, ConfidenceFormulaOnHandValues) {
  // Eq. (4): (0.8 - 0.3) / (0.55 - 0.3) = 2.
  EXPECT_DOUBLE_EQ(YawConfidence(0.8, 0.55, 0.3), 2.0);
  EXPECT_DOUBLE_EQ(YawConfidence(0.5, 0.5, 0.1), 1.0);
  EXPECT_TRUE(std::isinf(YawConfidence(0.8, 0.2, 0.3)));
  EXPECT_TRUE(std::isnan(YawConfidence(0.3, 0.3, 0.3)));
}

TEST(YawVote, MirrorPosesGiveTwoModesAndAConfidenceNearOne) {
  // The paper's rice packet: +-50 degrees match equally well (Fig. 6).
  const std::vector<double> yaws = TrainingYaws(72);
  std::vector<double> mu(72, 0.2);
  for (size_t i = 0; i < yaws.size(); ++i) {
    const double a = YawDifferenceRad(yaws[i], 50 * kDegree) / (10 * kDegree);
    const double b = YawDifferenceRad(yaws[i], -50 * kDegree) / (10 * kDegree);
    mu[i] += 0.5 * std::exp(-0.5 * a * a) + 0.48 * std::exp(-0.5 * b * b);
  }
  const YawEstimate e = EstimateYaw(mu, yaws);
  EXPECT_LT(YawDifferenceRad(e.best.yaw_rad, 50 * kDegree), 1 * kDegree);
  ASSERT_TRUE(e.second.has_value());
  EXPECT_LT(YawDifferenceRad(e.second->yaw_rad, -50 * kDegree), 1 * kDegree);
  EXPECT_GT(e.confidence, 1.0);
  EXPECT_LT(e.confidence, 1.1);
  EXPECT_TRUE(IsMirrorConfusion(e.second->yaw_rad, e.best.yaw_rad, 0, 2 * kDegree));
  EXPECT_FALSE(IsMirrorConfusion(e.best.yaw_rad, e.best.yaw_rad, 0, 2 * kDegree));
  EXPECT_NEAR(MirrorYawRad(50 * kDegree), 310 * kDegree, 1e-12);
  EXPECT_NEAR(MirrorYawRad(10 * kDegree, 90 * kDegree), 170 * kDegree, 1e-12);
}

TEST(YawVote, WrapsAroundTheCircle) {
  // Training images either side of 0/360 vote together for a yaw near 0.
  const std::vector<double> yaws = {355 * kDegree, 5 * kDegree, 180 * kDegree};
  const std::vector<double> mu = {1.0, 1.0, 0.1};
  const YawEstimate e = EstimateYaw(mu, yaws);
  EXPECT_LT(YawDifferenceRad(e.best.yaw_rad, 0), 0.2 * kDegree) << e.best.yaw_rad / kDegree;
  // The likelihood sums the kernel over the circle: P(0) = 2 exp(-25/50) for sigma 5.
  const std::vector<double> p = YawLikelihood(mu, yaws, 5 * kDegree, 1 * kDegree);
  ASSERT_EQ(p.size(), 360u);
  EXPECT_NEAR(p[0], 2 * std::exp(-0.5), 1e-9);
  EXPECT_NEAR(p[180], 0.1, 1e-9);
  // Yaws given outside [0, 2 pi) mean the same.
  const std::vector<double> shifted = {-5 * kDegree, 365 * kDegree, -180 * kDegree};
  EXPECT_EQ(YawLikelihood(mu, shifted, 5 * kDegree, 1 * kDegree).size(), 360u);
  EXPECT_LT(YawDifferenceRad(EstimateYaw(mu, shifted).best.yaw_rad, 0), 0.2 * kDegree);
}

TEST(YawVote, SmoothingBeatsWinnerTakesAllOnNoisyMatches) {
  // The paper's finding (sec. IV-B: sigma = 0 was inferior), and the measurement behind the
  // default sigma: mean error over noisy synthetic match curves.
  const std::vector<double> yaws = TrainingYaws(70);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> truth_draw(0, 2 * M_PI);
  const double sigmas[] = {0, 2, 5, 10};
  double mean_error[4] = {0, 0, 0, 0};
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    const double truth = truth_draw(rng);
    const std::vector<double> mu = SyntheticMatches(yaws, truth, 20, 0.15, 100 + t);
    for (int s = 0; s < 4; ++s) {
      YawVoteOptions options;
      options.sigma_deg = sigmas[s];
      mean_error[s] +=
          YawDifferenceRad(EstimateYaw(mu, yaws, options).best.yaw_rad, truth) / kDegree / trials;
    }
  }
  std::printf("[ yaw err  ] mean error (deg), sigma 0 / 2 / 5 / 10: %.2f / %.2f / %.2f / %.2f\n",
              mean_error[0], mean_error[1], mean_error[2], mean_error[3]);
  EXPECT_LT(mean_error[2], mean_error[0]);
  EXPECT_LT(mean_error[2], 5.0);
}

TEST(YawVote, BadInputThrows) {
  EXPECT_THROW(EstimateYaw({}, {}), std::invalid_argument);
  EXPECT_THROW(EstimateYaw({1.0}, {0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(EstimateYaw({-1.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(EstimateYaw({std::nan("")}, {0.0}), std::invalid_argument);
  YawVoteOptions bad;
  bad.sigma_deg = -1;
  EXPECT_THROW(EstimateYaw({1.0}, {0.0}, bad), OptionError);
}

TEST(YawVote, FlatMatchesHaveNoConfidence) {
  const std::vector<double> yaws = TrainingYaws(10);
  const YawEstimate e = EstimateYaw(std::vector<double>(10, 0.0), yaws);
  EXPECT_TRUE(std::isnan(e.confidence));
}

}  // namespace
}  // namespace evalrun
