#include "match/brute_force.h"

#include <algorithm>
#include <memory>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "histogram/distance.h"
#include "match/synthetic_histograms.h"

namespace evalrun {
namespace {

constexpr DistanceType kAllDistances[] = {DistanceType::kL1, DistanceType::kL2,
                                          DistanceType::kChiSquare, DistanceType::kIntersection,
                                          DistanceType::kHellinger};

std::vector<float> RandomHistogram(size_t dimension, std::mt19937& rng) {
  std::uniform_real_distribution<float> uniform(0, 1);
  std::vector<float> histogram(dimension);
  float total = 0;
  for (size_t i = 0; i < dimension; ++i) {
    histogram[i] = i % 4 == 1 ? 0.0f : uniform(rng);  // some empty bins
    total += histogram[i];
  }
  for (float& value : histogram) value /= total;
  return histogram;
}

std::shared_ptr<Database> RandomDatabase(size_t dimension, size_t entries, int objects,
                                         uint32_t seed) {
  std::mt19937 rng(seed);
  auto database = std::make_shared<Database>(dimension);
  for (size_t i = 0; i < entries; ++i)
    database->Add(RandomHistogram(dimension, rng),
                  EntryLabel{static_cast<int32_t>(i % static_cast<size_t>(objects)),
                             static_cast<int32_t>(i), 0});
  return database;
}

// The specification: every entry's distance (the smallest over the query histograms, the
// first histogram on ties), the best per group, sorted by (distance, entry), the first k.
std::vector<Match> NaiveSearch(const Database& database, DistanceType type,
                               const std::vector<std::vector<float>>& queries, size_t k,
                               MatchGroup group) {
  std::vector<Match> all;
  for (size_t i = 0; i < database.size(); ++i) {
    Match best{static_cast<uint32_t>(i), 0, -1};
    for (size_t h = 0; h < queries.size(); ++h) {
      const float d = ComputeDistance(type, queries[h], database.histogram(i));
      if (best.query_histogram < 0 || d < best.distance) {
        best.distance = d;
        best.query_histogram = static_cast<int32_t>(h);
      }
    }
    all.push_back(best);
  }
  std::sort(all.begin(), all.end(), [](const Match& a, const Match& b) {
    return std::tie(a.distance, a.entry) < std::tie(b.distance, b.entry);
  });
  std::vector<Match> result;
  std::vector<int32_t> seen;
  for (const Match& match : all) {
    if (group == MatchGroup::kObject) {
      const int32_t object = database.label(match.entry).object;
      if (std::find(seen.begin(), seen.end(), object) != seen.end()) continue;
      seen.push_back(object);
    }
    result.push_back(match);
    if (result.size() == k) break;
  }
  return result;
}

TEST(BruteForceTest, TopKEqualsANaiveSortOnRandomData) {
  std::mt19937 rng(11);
  for (size_t dimension : {37, 64}) {
    const auto database = RandomDatabase(dimension, 600, 10, 7);
    for (DistanceType type : kAllDistances) {
      for (bool abandon : {false, true}) {
        BruteForceOptions options;
        options.early_abandoning = abandon;
        const BruteForceMatcher matcher(database, type, options);
        for (int q = 0; q < 10; ++q) {
          const std::vector<float> query = RandomHistogram(dimension, rng);
          for (size_t k : {1, 7, 50}) {
            EXPECT_EQ(matcher.Search(query, k),
                      NaiveSearch(*database, type, {query}, k, MatchGroup::kEntry))
                << DistanceName(type) << " D=" << dimension << " k=" << k << " abandon=" << abandon;
          }
        }
      }
    }
  }
}

TEST(BruteForceTest, EarlyAbandoningGivesIdenticalResultsOnClusteredData) {
  testing::SyntheticOptions synthetic_options;
  synthetic_options.shapes = 3;
  synthetic_options.colours = 3;
  synthetic_options.azimuths = 12;
  synthetic_options.elevations = 10;
  const testing::SyntheticHistograms synthetic(synthetic_options);
  const auto database = synthetic.MakeDatabase();
  const auto queries = synthetic.MakeQueries(40, 0.15, 1);
  for (DistanceType type : kAllDistances) {
    BruteForceOptions plain;
    plain.early_abandoning = false;
    const BruteForceMatcher exact(database, type, plain);
    const BruteForceMatcher abandoning(database, type);
    for (const auto& query : queries) {
      for (size_t k : {1, 5}) {
        for (MatchGroup group : {MatchGroup::kEntry, MatchGroup::kObject}) {
          const auto expected = exact.Search(query.histogram, k, group);
          EXPECT_EQ(abandoning.Search(query.histogram, k, group), expected) << DistanceName(type);
          ASSERT_EQ(expected.size(), k);
          // Reported distances are the distance functions' values, bit for bit.
          EXPECT_EQ(expected[0].distance,
                    ComputeDistance(type, query.histogram, database->histogram(expected[0].entry)));
        }
      }
    }
  }
}

// VCSH-sized: the scan switches between abandoning and plain windows as the bound loosens
// (top-20 objects) and tightens (top-1); results must not depend on it.
TEST(BruteForceTest, EarlyAbandoningGivesIdenticalResultsAtFullSize) {
  const testing::SyntheticHistograms synthetic;
  const auto database = synthetic.MakeDatabase();
  BruteForceOptions plain;
  plain.early_abandoning = false;
  const BruteForceMatcher exact(database, DistanceType::kChiSquare, plain);
  const BruteForceMatcher abandoning(database, DistanceType::kChiSquare);
  for (const auto& query : synthetic.MakeQueries(6, 0.3, 4)) {
    for (size_t k : {1, 20}) {
      for (MatchGroup group : {MatchGroup::kEntry, MatchGroup::kObject}) {
        EXPECT_EQ(abandoning.Search(query.histogram, k, group),
                  exact.Search(query.histogram, k, group));
      }
    }
  }
}

TEST(BruteForceTest, TiesGoToTheLowerIndex) {
  auto database = std::make_shared<Database>(20);
  std::mt19937 rng(1);
  const std::vector<float> a = RandomHistogram(20, rng);
  const std::vector<float> b = RandomHistogram(20, rng);
  for (int i = 0; i < 6; ++i) database->Add(i % 2 ? a : b, EntryLabel{i % 3, i, 0});
  for (bool abandon : {false, true}) {
    BruteForceOptions options;
    options.early_abandoning = abandon;
    const BruteForceMatcher matcher(database, DistanceType::kChiSquare, options);
    const auto matches = matcher.Search(a, 4);
    ASSERT_EQ(matches.size(), 4u);
    EXPECT_EQ(matches[0].entry, 1u);
    EXPECT_EQ(matches[1].entry, 3u);
    EXPECT_EQ(matches[2].entry, 5u);
    EXPECT_EQ(matches[0].distance, 0.0f);
    EXPECT_EQ(matches[3].entry, 0u);
    // By object: objects 1, 0, 2 hold copies of `a` at entries 1, 3, 5.
    const auto objects = matcher.Search(a, 3, MatchGroup::kObject);
    ASSERT_EQ(objects.size(), 3u);
    EXPECT_EQ(objects[0].entry, 1u);
    EXPECT_EQ(objects[1].entry, 3u);
    EXPECT_EQ(objects[2].entry, 5u);
  }
}

TEST(BruteForceTest, ObjectsAndMultiHistogramQueriesMatchTheNaiveDefinition) {
  std::mt19937 rng(4);
  const auto database = RandomDatabase(48, 400, 9, 3);
  for (DistanceType type : kAllDistances) {
    const BruteForceMatcher matcher(database, type);
    for (int q = 0; q < 5; ++q) {
      // OUR-CVFH-like: 1 to 4 histograms per query.
      std::vector<std::vector<float>> query;
      for (int h = 0; h <= q % 4; ++h) query.push_back(RandomHistogram(48, rng));
      for (MatchGroup group : {MatchGroup::kEntry, MatchGroup::kObject}) {
        for (size_t k : {1, 4, 20}) {
          EXPECT_EQ(matcher.Search(query, k, group), NaiveSearch(*database, type, query, k, group))
              << DistanceName(type) << " k=" << k << " histograms=" << query.size();
        }
      }
    }
  }
}

TEST(BruteForceTest, FewerEntriesThanK) {
  const auto database = RandomDatabase(16, 5, 2, 9);
  const BruteForceMatcher matcher(database, DistanceType::kL1);
  std::mt19937 rng(2);
  const auto query = RandomHistogram(16, rng);
  EXPECT_EQ(matcher.Search(query, 10).size(), 5u);
  EXPECT_EQ(matcher.Search(query, 10, MatchGroup::kObject).size(), 2u);
  EXPECT_TRUE(matcher.Search(query, 0).empty());
  EXPECT_TRUE(matcher.Search(std::vector<std::vector<float>>{}, 3).empty());
  const BruteForceMatcher empty(std::make_shared<Database>(16), DistanceType::kL1);
  EXPECT_TRUE(empty.Search(query, 3).empty());
  EXPECT_THROW(matcher.Search(std::vector<float>(15, 0.0f), 1), std::logic_error);
  EXPECT_THROW(matcher.Search(std::vector<float>(16, NAN), 1), std::logic_error);
}

}  // namespace
}  // namespace evalrun
