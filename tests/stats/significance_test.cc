#include "stats/significance.h"

#include <gtest/gtest.h>

namespace evalrun {
namespace {

TEST(McNemarExactPTest, BinomialTails) {
  // 2 against 8 discordant cases: 2 P(X <= 2), X ~ B(10, 1/2) = 2 (1 + 10 + 45) / 1024.
  EXPECT_NEAR(McNemarExactP(2, 8), 112.0 / 1024.0, 1e-12);
  EXPECT_NEAR(McNemarExactP(8, 2), 112.0 / 1024.0, 1e-12);
  // 0 against 6: 2 / 64.
  EXPECT_NEAR(McNemarExactP(0, 6), 2.0 / 64.0, 1e-12);
  EXPECT_EQ(McNemarExactP(5, 5), 1.0);
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);
}

TEST(McNemarExactPTest, LargeCountsNeitherUnderflowNorExceedOne) {
  EXPECT_GT(McNemarExactP(1000, 1100), 0.01);
  EXPECT_LT(McNemarExactP(1000, 1100), 0.05);
  EXPECT_LT(McNemarExactP(100, 2000), 1e-100);
  EXPECT_GE(McNemarExactP(100, 2000), 0.0);
  EXPECT_LE(McNemarExactP(1500, 1501), 1.0);
}

TEST(HolmAdjustTest, StepDown) {
  // Sorted 0.005, 0.01, 0.03, 0.04 scale by 4, 3, 2, 1 to 0.02, 0.03, 0.06, 0.04 -> 0.06.
  const std::vector<double> adjusted = HolmAdjust({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adjusted.size(), 4u);
  EXPECT_NEAR(adjusted[0], 0.03, 1e-12);
  EXPECT_NEAR(adjusted[1], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[2], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[3], 0.02, 1e-12);
  EXPECT_EQ(HolmAdjust({0.6, 0.9})[1], 1.0);
  EXPECT_TRUE(HolmAdjust({}).empty());
}

}  // namespace
}  // namespace evalrun
