#include "histogram/distance.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/error.h"

namespace evalrun {
namespace {

using V = std::vector<float>;

// a = (½, ½, 0, 0), b = (¼, ¼, ½, 0): the last bin is 0 in both (χ² must skip it, not divide
// by zero).
const std::vector<float> kA = {0.5f, 0.5f, 0.0f, 0.0f};
const std::vector<float> kB = {0.25f, 0.25f, 0.5f, 0.0f};

TEST(DistanceTest, L1ByHand) {
  // |¼| + |¼| + |½| + 0
  EXPECT_FLOAT_EQ(L1Distance(kA, kB), 1.0f);
}

TEST(DistanceTest, L2ByHand) {
  // √(1/16 + 1/16 + 1/4) = √(3/8)
  EXPECT_FLOAT_EQ(L2Distance(kA, kB), std::sqrt(0.375f));
}

TEST(DistanceTest, ChiSquareByHandSkipsEmptyBins) {
  // (¼)²/¾ + (¼)²/¾ + (½)²/½ + (bin 4 skipped) = 1/12 + 1/12 + 1/2 = 2/3
  EXPECT_FLOAT_EQ(ChiSquareDistance(kA, kB), 2.0f / 3.0f);
  const std::vector<float> zeros(4, 0.0f);
  EXPECT_EQ(ChiSquareDistance(zeros, zeros), 0.0f);
  // One side empty: every bin gives (a − 0)²/a = a, so χ² is the other's mass.
  EXPECT_FLOAT_EQ(ChiSquareDistance(kA, zeros), 1.0f);
  // Disjoint normalised histograms: 2.
  EXPECT_FLOAT_EQ(ChiSquareDistance(V{1, 0}, V{0, 1}), 2.0f);
}

TEST(DistanceTest, IntersectionByHand) {
  // 1 − (min(½,¼) + min(½,¼) + 0 + 0) = 1 − ½
  EXPECT_FLOAT_EQ(IntersectionDistance(kA, kB), 0.5f);
  EXPECT_FLOAT_EQ(IntersectionDistance(kA, kA), 0.0f);
  EXPECT_FLOAT_EQ(IntersectionDistance(V{1, 0}, V{0, 1}), 1.0f);
  // The CCH paper's µ on unnormalised histograms: 1 − Σ min = 1 − (2 + 1) = −2.
  EXPECT_FLOAT_EQ(IntersectionDistance(V{2, 3}, V{4, 1}), -2.0f);
}

TEST(DistanceTest, HellingerByHand) {
  // √(½ ((√½ − ½)² · 2 + (√½)²)) = √(1 − Σ √(ab)) = √(1 − 2 √(1/8))
  EXPECT_NEAR(HellingerDistance(kA, kB), std::sqrt(1.0 - 2.0 * std::sqrt(0.125)), 1e-6);
  EXPECT_FLOAT_EQ(HellingerDistance(V{1, 0}, V{0, 1}), 1.0f);
  EXPECT_EQ(HellingerDistance(kA, kA), 0.0f);
}

// Double-precision references, straight from the formulas.
double Reference(DistanceType type, const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double x = a[i], y = b[i];
    switch (type) {
      case DistanceType::kL1:
        sum += std::fabs(x - y);
        break;
      case DistanceType::kL2:
        sum += (x - y) * (x - y);
        break;
      case DistanceType::kChiSquare:
        if (x + y > 0) sum += (x - y) * (x - y) / (x + y);
        break;
      case DistanceType::kIntersection:
        sum += std::min(x, y);
        break;
      case DistanceType::kHellinger:
        sum += (std::sqrt(x) - std::sqrt(y)) * (std::sqrt(x) - std::sqrt(y));
        break;
    }
  }
  if (type == DistanceType::kL2) return std::sqrt(sum);
  if (type == DistanceType::kIntersection) return 1 - sum;
  if (type == DistanceType::kHellinger) return std::sqrt(0.5 * sum);
  return sum;
}

TEST(DistanceTest, EveryLengthMatchesTheFormula) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uniform(0, 1);
  for (size_t size : {1, 2, 15, 16, 17, 31, 33, 308, 960}) {
    std::vector<float> a(size), b(size);
    for (size_t i = 0; i < size; ++i) {
      // Some exact zeros, in one or both.
      a[i] = i % 5 == 0 ? 0.0f : uniform(rng);
      b[i] = i % 7 == 0 ? 0.0f : uniform(rng);
    }
    for (DistanceType type : {DistanceType::kL1, DistanceType::kL2, DistanceType::kChiSquare,
                              DistanceType::kIntersection, DistanceType::kHellinger}) {
      const double expected = Reference(type, a, b);
      EXPECT_NEAR(ComputeDistance(type, a, b), expected, 1e-5 * (1 + std::fabs(expected)))
          << DistanceName(type) << " over " << size << " bins";
    }
  }
}

TEST(DistanceTest, SymmetricAndZeroOnIdentical) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uniform(0, 1);
  std::vector<float> a(100), b(100);
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = uniform(rng);
    b[i] = uniform(rng);
  }
  for (DistanceType type :
       {DistanceType::kL1, DistanceType::kL2, DistanceType::kChiSquare, DistanceType::kHellinger}) {
    EXPECT_EQ(ComputeDistance(type, a, b), ComputeDistance(type, b, a)) << DistanceName(type);
    EXPECT_EQ(ComputeDistance(type, a, a), 0.0f) << DistanceName(type);
  }
  EXPECT_NEAR(IntersectionDistance(a, b), IntersectionDistance(b, a), 1e-5);
}

TEST(DistanceTest, DifferentSizesAreABug) {
  EXPECT_THROW(L1Distance(std::vector<float>{1, 2}, std::vector<float>{1}), std::logic_error);
}

TEST(DistanceTest, RegistryNamesRoundTrip) {
  const std::vector<std::string> names = DistanceNames();
  EXPECT_EQ(names, (std::vector<std::string>{"chi2", "hellinger", "intersection", "l1", "l2"}));
  for (const auto& name : names) EXPECT_EQ(DistanceName(ParseDistance(name)), name);
  EXPECT_EQ(ParseDistance("chi2"), DistanceType::kChiSquare);
}

TEST(DistanceTest, UnknownDistanceListsTheKnownOnes) {
  try {
    ParseDistance("emd");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_NE(message.find("\"emd\""), std::string::npos) << message;
    for (const auto& name : DistanceNames())
      EXPECT_NE(message.find(name), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace evalrun
