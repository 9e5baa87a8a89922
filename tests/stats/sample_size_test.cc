#include "stats/sample_size.h"

#include <gtest/gtest.h>

namespace evalrun {
namespace {

TEST(SampleSizeTest, UnpairedTwoProportions) {
  // 80 % against 85 %, 5 % two-sided, 80 % power: 905.4 per group (Fleiss et al. eq. 4.14).
  EXPECT_EQ(ViewsToDetectUnpaired(0.8, 0.05, 0.95, 0.8), 906u);
  // A larger difference needs far fewer views; the direction does not matter much.
  EXPECT_LT(ViewsToDetectUnpaired(0.8, 0.15, 0.95, 0.8), 120u);
  EXPECT_GT(ViewsToDetectUnpaired(0.8, -0.05, 0.95, 0.8), 800u);
}

TEST(SampleSizeTest, PairedNeedsFewerWhenPipelinesAgree) {
  // Connor (1987): discordant 10 %, difference 5 points: 311.6.
  EXPECT_EQ(ViewsToDetectPaired(0.1, 0.05, 0.95, 0.8), 312u);
  EXPECT_LT(ViewsToDetectPaired(0.1, 0.05, 0.95, 0.8), ViewsToDetectUnpaired(0.8, 0.05, 0.95, 0.8));
  EXPECT_GT(ViewsToDetectPaired(0.3, 0.05, 0.95, 0.8), 312u);
}

}  // namespace
}  // namespace evalrun
