#include "metrics/recognition.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace evalrun {
namespace {

TEST(RecognitionTest, RanksCountDistinctObjects) {
  const std::vector<std::string> ranked{"mug", "mug", "bowl", "mug", "can", "box"};
  EXPECT_EQ(RankOfTruth(ranked, "mug"), 1);
  EXPECT_EQ(RankOfTruth(ranked, "bowl"), 2);
  EXPECT_EQ(RankOfTruth(ranked, "can"), 3);
  EXPECT_EQ(RankOfTruth(ranked, "ball"), 0);
  EXPECT_TRUE(Top1Correct(ranked, "mug"));
  EXPECT_FALSE(Top1Correct(ranked, "bowl"));
  EXPECT_FALSE(Top1Correct({}, "mug"));
  EXPECT_FALSE(TopKCorrect(ranked, "can", 2));
  EXPECT_TRUE(TopKCorrect(ranked, "can", 3));
  EXPECT_FALSE(TopKCorrect(ranked, "ball", 100));
  EXPECT_THROW(TopKCorrect(ranked, "mug", 0), std::logic_error);
}

}  // namespace
}  // namespace evalrun
