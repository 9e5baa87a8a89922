#include "stats/intervals.h"

#include <cmath>

#include <gtest/gtest.h>

namespace evalrun {
namespace {

TEST(NormalQuantileTest, KnownQuantiles) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(NormalQuantile(0.8), 0.841621, 1e-6);
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-9);
  EXPECT_NEAR(TwoSidedZ(0.99), 2.575829, 1e-6);
}

// Newcombe (1998), Statistics in Medicine 17:857, Table II, method 3 (Wilson score).
TEST(WilsonIntervalTest, NewcombesTextbookCases) {
  const struct {
    size_t successes, trials;
    double low, high;
  } cases[] = {{81, 263, 0.2553, 0.3662},
               {15, 148, 0.0624, 0.1605},
               {0, 20, 0.0, 0.1611},
               {1, 29, 0.0061, 0.1718}};
  for (const auto& c : cases) {
    const Interval interval = WilsonInterval(c.successes, c.trials, 0.95);
    EXPECT_NEAR(interval.low, c.low, 5e-5) << c.successes << "/" << c.trials;
    EXPECT_NEAR(interval.high, c.high, 5e-5) << c.successes << "/" << c.trials;
  }
}

TEST(WilsonIntervalTest, AllRightKeepsRoomBelow) {
  // 60 / 60 is not certainty: the Wald interval would say [1, 1].
  const Interval interval = WilsonInterval(60, 60, 0.95);
  EXPECT_EQ(interval.high, 1.0);
  EXPECT_NEAR(interval.low, 0.9398, 1e-4);
  EXPECT_TRUE(std::isnan(WilsonInterval(0, 0, 0.95).low));
}

TEST(WilsonIntervalTest, WiderAtHigherConfidence) {
  const Interval at95 = WilsonInterval(50, 60, 0.95), at99 = WilsonInterval(50, 60, 0.99);
  EXPECT_LT(at99.low, at95.low);
  EXPECT_GT(at99.high, at95.high);
}

// Newcombe (1998), Table II (difference of independent proportions, method 10):
// 56/70 - 48/80 = 0.2000, 95 % interval [0.0524, 0.3339].
TEST(NewcombeDifferenceTest, NewcombesTextbookCase) {
  const Interval interval = NewcombeDifference(48, 80, 56, 70, 0.95);
  EXPECT_NEAR(interval.low, 0.0524, 5e-4);
  EXPECT_NEAR(interval.high, 0.3339, 5e-4);
}

TEST(NewcombePairedDifferenceTest, ContainsTheEstimateAndNarrowsWithAgreement) {
  PairedCounts agreeing{40, 2, 8, 10};  // second right 48 / 60, first right 42 / 60
  const Interval paired = NewcombePairedDifference(agreeing, 0.95);
  EXPECT_LT(paired.low, 0.1);
  EXPECT_GT(paired.high, 0.1);
  // Strongly associated outcomes: tighter than treating the runs as independent.
  const Interval independent = NewcombeDifference(42, 60, 48, 60, 0.95);
  EXPECT_GT(paired.low, independent.low);
  EXPECT_LT(paired.high, independent.high);
  // Swapping the two mirrors the interval.
  const Interval swapped = NewcombePairedDifference({40, 8, 2, 10}, 0.95);
  EXPECT_NEAR(swapped.low, -paired.high, 1e-12);
  EXPECT_NEAR(swapped.high, -paired.low, 1e-12);
}

TEST(BootstrapIntervalTest, SameSeedSameIntervalAndItBracketsTheMedian) {
  std::vector<double> values;
  for (int i = 0; i < 101; ++i) values.push_back(i * 0.5);  // median 25
  const Interval a = BootstrapInterval(values, Statistic::kMedian, 1000, 0.95, 7);
  const Interval b = BootstrapInterval(values, Statistic::kMedian, 1000, 0.95, 7);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_LT(a.low, 25);
  EXPECT_GT(a.high, 25);
  // The median of 101 uniform values has a standard error of about 2.5: the interval spans
  // roughly +-5, not +-0.5 or +-25.
  EXPECT_GT(a.high - a.low, 5);
  EXPECT_LT(a.high - a.low, 20);
  const Interval other_seed = BootstrapInterval(values, Statistic::kMedian, 1000, 0.95, 8);
  EXPECT_NE(other_seed.low + other_seed.high, a.low + a.high);
}

TEST(BootstrapIntervalTest, MeanOfConstantValuesAndEmptyInput) {
  const Interval constant = BootstrapInterval({3, 3, 3}, Statistic::kMean, 200, 0.95, 1);
  EXPECT_EQ(constant.low, 3);
  EXPECT_EQ(constant.high, 3);
  EXPECT_TRUE(std::isnan(BootstrapInterval({}, Statistic::kMean, 200, 0.95, 1).low));
  EXPECT_TRUE(std::isnan(BootstrapInterval({1, 2}, Statistic::kMean, 0, 0.95, 1).high));
}

}  // namespace
}  // namespace evalrun
