#include "match/kdtree.h"

#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "histogram/distance.h"
#include "match/brute_force.h"
#include "match/synthetic_histograms.h"
#include "util/error.h"

namespace evalrun {
namespace {

// The VCSH-sized clustered database (49 objects × 1,260 views × 960 bins), built once.
struct Clustered {
  std::shared_ptr<Database> database;
  std::vector<testing::SyntheticQuery> queries;
};

const Clustered& Data() {
  static const Clustered* data = [] {
    auto* d = new Clustered;
    const testing::SyntheticHistograms synthetic;
    d->database = synthetic.MakeDatabase();
    d->queries = synthetic.MakeQueries(300, 0.15, 3);
    return d;
  }();
  return *data;
}

TEST(KdTreeTest, AgreesWithExactTopOneOnAClusteredDatabase) {
  const Clustered& data = Data();
  ASSERT_EQ(data.database->size(), 49u * 1260u);
  for (DistanceType type : {DistanceType::kChiSquare, DistanceType::kL1}) {
    const BruteForceMatcher exact(data.database, type);
    const KdTreeMatcher forest(data.database, type);  // defaults: 4 trees, 512 checks
    int same_object = 0, same_entry = 0;
    for (const auto& query : data.queries) {
      const Match expected = exact.Search(query.histogram, 1)[0];
      const auto found = forest.Search(query.histogram, 1);
      ASSERT_EQ(found.size(), 1u);
      same_entry += found[0].entry == expected.entry;
      same_object += data.database->label(found[0].entry).object ==
                     data.database->label(expected.entry).object;
      // A found entry's distance is exact.
      EXPECT_EQ(found[0].distance,
                ComputeDistance(type, query.histogram, data.database->histogram(found[0].entry)));
    }
    const double n = static_cast<double>(data.queries.size());
    EXPECT_GE(same_object / n, 0.99) << DistanceName(type);
    EXPECT_GE(same_entry / n, 0.95) << DistanceName(type);
  }
}

TEST(KdTreeTest, SameSeedSameResultsForAnyThreadCount) {
  const Clustered& data = Data();
  KdTreeOptions one_thread;
  one_thread.trees = 3;
  one_thread.checks = 64;  // few checks: results depend on the forest's exact shape
  one_thread.threads = 1;
  KdTreeOptions two_threads = one_thread;
  two_threads.threads = 2;
  KdTreeOptions other_seed = one_thread;
  other_seed.seed = 2;
  const KdTreeMatcher a(data.database, DistanceType::kChiSquare, one_thread);
  const KdTreeMatcher b(data.database, DistanceType::kChiSquare, two_threads);
  const KdTreeMatcher c(data.database, DistanceType::kChiSquare, other_seed);
  int differ_with_seed = 0;
  for (size_t q = 0; q < 100; ++q) {
    const auto& histogram = data.queries[q].histogram;
    const auto expected = a.Search(histogram, 5);
    EXPECT_EQ(b.Search(histogram, 5), expected);
    differ_with_seed += c.Search(histogram, 5) != expected;
  }
  // Another seed is another forest (evidence the seed is what fixes it).
  EXPECT_GT(differ_with_seed, 0);
}

TEST(KdTreeTest, ConcurrentSearchesEqualSequentialOnes) {
  const Clustered& data = Data();
  const KdTreeMatcher forest(data.database, DistanceType::kChiSquare);
  const auto low_checks = forest.WithChecks(32);
  std::vector<std::vector<Match>> sequential, concurrent(100);
  for (size_t q = 0; q < 100; ++q)
    sequential.push_back(low_checks->Search(data.queries[q].histogram, 3, MatchGroup::kObject));
  std::vector<std::thread> threads;
  for (size_t t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t q = t; q < 100; q += 4)
        concurrent[q] = low_checks->Search(data.queries[q].histogram, 3, MatchGroup::kObject);
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(concurrent, sequential);
}

TEST(KdTreeTest, MoreChecksNeverHurtMuch) {
  const Clustered& data = Data();
  const BruteForceMatcher exact(data.database, DistanceType::kChiSquare);
  const KdTreeMatcher forest(data.database, DistanceType::kChiSquare);
  int few = 0, many = 0;
  const auto few_checks = forest.WithChecks(16);
  const auto many_checks = forest.WithChecks(2048);
  for (size_t q = 0; q < 100; ++q) {
    const auto& histogram = data.queries[q].histogram;
    const uint32_t expected = exact.Search(histogram, 1)[0].entry;
    few += few_checks->Search(histogram, 1)[0].entry == expected;
    many += many_checks->Search(histogram, 1)[0].entry == expected;
  }
  EXPECT_GE(many, few);
  EXPECT_GE(many, 98);
}

TEST(KdTreeTest, SmallAndDegenerateDatabases) {
  auto database = std::make_shared<Database>(4);
  const KdTreeMatcher empty(database, DistanceType::kL2);
  EXPECT_TRUE(empty.Search(std::vector<float>{0, 0, 0, 0}, 1).empty());
  // Identical points: every split degenerates to the middle.
  for (int i = 0; i < 9; ++i) database->Add(std::vector<float>{1, 1, 1, 1}, EntryLabel{i, 0, 0});
  database->Add(std::vector<float>{0, 0, 0, 2}, EntryLabel{9, 0, 0});
  const KdTreeMatcher forest(database, DistanceType::kL2);
  const auto matches = forest.Search(std::vector<float>{1, 1, 1, 1}, 3);
  ASSERT_EQ(matches.size(), 3u);
  EXPECT_EQ(matches[0].distance, 0.0f);
  const auto far = forest.Search(std::vector<float>{0, 0, 0, 2}, 1);
  EXPECT_EQ(far[0].entry, 9u);
}

TEST(KdTreeTest, IntersectionIsRejected) {
  auto database = std::make_shared<Database>(4);
  try {
    KdTreeMatcher forest(database, DistanceType::kIntersection);
    FAIL() << "built a kd-tree for intersection";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("intersection"), std::string::npos);
  }
}

}  // namespace
}  // namespace evalrun
