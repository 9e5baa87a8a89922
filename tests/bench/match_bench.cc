// Nearest-neighbour search over a VCSH-sized database: 49 objects × 1,260 views of 960-bin
// normalised histograms (tests/match/synthetic_histograms.h), 237 MB of float32 bins.
//   match_bench [--benchmark_filter=BruteForce]
// Targets (issue 4, "Speed"): exact χ² top-1 <= 10 ms a query (a plain scan is bound by
// memory bandwidth near 25 ms); kd-tree <= 2 ms a query at >= 99 % agreement with exact top-1.
// Queries are 256 random off-grid views per noise level (argument `noise`: 0 = 15 % bin noise,
// 1 = 30 %), searched round-robin; exact χ² top-1 answers are computed once, untimed. Counters:
//   agree_entry   fraction of queries whose top-1 entry equals the exact top-1 entry
//   agree_object  ... whose top-1 object equals the exact top-1 object
//   correct       ... whose top-1 object is the query's true object
//   build_s       seconds to build the kd-trees (all cores)
//   flann_*       FLANN 1.9's own KDTreeIndex<ChiSquareDistance>, the reference the kd-tree
//                 matcher re-implements deterministically (its build is not seeded).

#include <benchmark/benchmark.h>

#include <flann/flann.hpp>

#include <map>
#include <memory>
#include <vector>

#include "histogram/distance.h"
#include "match/brute_force.h"
#include "match/kdtree.h"
#include "match/synthetic_histograms.h"
#include "util/timer.h"

namespace evalrun {
namespace {

constexpr int kQueries = 256;
constexpr double kNoise[] = {0.15, 0.30};

const std::shared_ptr<Database>& SharedDatabase() {
  static const auto* database =
      new std::shared_ptr<Database>(testing::SyntheticHistograms().MakeDatabase());
  return *database;
}

struct QuerySet {
  std::vector<testing::SyntheticQuery> queries;
  std::vector<Match> exact;  // χ² top-1 per query
};

const QuerySet& Queries(int64_t noise) {
  static std::map<int64_t, QuerySet> sets;
  QuerySet& set = sets[noise];
  if (set.queries.empty()) {
    set.queries = testing::SyntheticHistograms().MakeQueries(kQueries, kNoise[noise], 7);
    const BruteForceMatcher exact(SharedDatabase(), DistanceType::kChiSquare);
    for (const auto& query : set.queries) set.exact.push_back(exact.Search(query.histogram, 1)[0]);
  }
  return set;
}

// Runs `search(query) -> top-1 entry` round-robin over the queries and sets the counters
// (agreement with exact χ² only when `compare_to_exact`).
template <typename Search>
void RunQueries(benchmark::State& state, const QuerySet& set, bool compare_to_exact,
                Search&& search) {
  const Database& database = *SharedDatabase();
  size_t q = 0;
  std::vector<int64_t> top(kQueries, -1);
  for (auto _ : state) {
    const int64_t entry = search(set.queries[q].histogram);
    benchmark::DoNotOptimize(entry);
    top[q] = entry;
    q = (q + 1) % kQueries;
  }
  int searched = 0, entries = 0, objects = 0, correct = 0;
  for (int i = 0; i < kQueries; ++i) {
    if (top[i] < 0) continue;
    ++searched;
    const auto entry = static_cast<uint32_t>(top[i]);
    entries += entry == set.exact[i].entry;
    objects += database.label(entry).object == database.label(set.exact[i].entry).object;
    correct += database.label(entry).object == set.queries[i].object;
  }
  if (compare_to_exact) {
    state.counters["agree_entry"] = static_cast<double>(entries) / searched;
    state.counters["agree_object"] = static_cast<double>(objects) / searched;
  }
  state.counters["correct"] = static_cast<double>(correct) / searched;
}

// Arguments: early abandoning (0: a plain scan), noise.
void BM_BruteForceChiSquare(benchmark::State& state) {
  BruteForceOptions options;
  options.early_abandoning = state.range(0) != 0;
  const BruteForceMatcher matcher(SharedDatabase(), DistanceType::kChiSquare, options);
  RunQueries(state, Queries(state.range(1)), true, [&](const std::vector<float>& query) -> int64_t {
    return matcher.Search(query, 1)[0].entry;
  });
}
BENCHMARK(BM_BruteForceChiSquare)
    ->ArgNames({"abandon", "noise"})
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Exact χ² top-k entries and top-k objects (arguments: k, group: 0 entries, 1 objects; noise
// 15 %): the bound is the k-th best, so abandoning prunes less as k grows.
void BM_BruteForceTopK(benchmark::State& state) {
  const BruteForceMatcher matcher(SharedDatabase(), DistanceType::kChiSquare);
  const QuerySet& set = Queries(0);
  const auto k = static_cast<size_t>(state.range(0));
  const auto group = state.range(1) ? MatchGroup::kObject : MatchGroup::kEntry;
  size_t q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(matcher.Search(set.queries[q].histogram, k, group));
    q = (q + 1) % kQueries;
  }
}
BENCHMARK(BM_BruteForceTopK)
    ->ArgNames({"k", "objects"})
    ->ArgsProduct({{5, 20}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Every distance, exact top-1 with early abandoning (arguments: DistanceType, noise).
void BM_BruteForceDistance(benchmark::State& state) {
  const auto type = static_cast<DistanceType>(state.range(0));
  const BruteForceMatcher matcher(SharedDatabase(), type);
  RunQueries(state, Queries(state.range(1)), type == DistanceType::kChiSquare,
             [&](const std::vector<float>& query) -> int64_t {
               return matcher.Search(query, 1)[0].entry;
             });
  state.SetLabel(std::string(DistanceName(type)));
}
BENCHMARK(BM_BruteForceDistance)
    ->ArgNames({"distance", "noise"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// OUR-CVFH-like queries: 4 histograms at once, L2, top-1 object (argument: noise).
void BM_BruteForceFourHistograms(benchmark::State& state) {
  const QuerySet& set = Queries(state.range(0));
  const BruteForceMatcher matcher(SharedDatabase(), DistanceType::kL2);
  size_t q = 0;
  for (auto _ : state) {
    std::vector<std::vector<float>> histograms;
    for (size_t h = 0; h < 4; ++h) histograms.push_back(set.queries[(q + h) % kQueries].histogram);
    benchmark::DoNotOptimize(matcher.Search(histograms, 1, MatchGroup::kObject));
    q = (q + 1) % kQueries;
  }
}
BENCHMARK(BM_BruteForceFourHistograms)->ArgNames({"noise"})->Arg(0)->Unit(benchmark::kMillisecond);

const KdTreeMatcher& Forest(int trees) {
  static std::map<int, std::unique_ptr<KdTreeMatcher>> forests;
  auto& forest = forests[trees];
  if (!forest) {
    KdTreeOptions options;
    options.trees = trees;
    forest = std::make_unique<KdTreeMatcher>(SharedDatabase(), DistanceType::kChiSquare, options);
  }
  return *forest;
}

// Arguments: trees, checks, noise. The forest is built once per tree count.
void BM_KdTreeChiSquare(benchmark::State& state) {
  const auto matcher =
      Forest(static_cast<int>(state.range(0))).WithChecks(static_cast<int>(state.range(1)));
  RunQueries(state, Queries(state.range(2)), true, [&](const std::vector<float>& query) -> int64_t {
    return matcher->Search(query, 1)[0].entry;
  });
  state.counters["build_s"] = matcher->build_seconds();
}
BENCHMARK(BM_KdTreeChiSquare)
    ->ArgNames({"trees", "checks", "noise"})
    ->ArgsProduct({{4, 8}, {32, 64, 128, 256, 512, 1024}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// FLANN's KDTreeIndex with its ChiSquareDistance, for reference (arguments: trees, checks,
// noise).
void BM_FlannChiSquare(benchmark::State& state) {
  using FlannIndex = flann::Index<flann::ChiSquareDistance<float>>;
  struct Built {
    std::vector<float> packed;  // FLANN keeps a pointer to the rows
    std::unique_ptr<FlannIndex> index;
    double seconds = 0;
  };
  static std::map<int64_t, Built> built;
  const Database& db = *SharedDatabase();
  Built& flann_index = built[state.range(0)];
  if (!flann_index.index) {
    flann_index.packed.resize(db.size() * db.dimension());
    for (size_t i = 0; i < db.size(); ++i)
      std::copy(db.row(i), db.row(i) + db.dimension(),
                flann_index.packed.begin() + static_cast<std::ptrdiff_t>(i * db.dimension()));
    const flann::Matrix<float> dataset(flann_index.packed.data(), db.size(), db.dimension());
    Timer timer;
    flann::seed_random(1);  // FLANN's split choices; its per-tree shuffle is not seeded
    flann_index.index = std::make_unique<FlannIndex>(
        dataset, flann::KDTreeIndexParams(static_cast<int>(state.range(0))));
    flann_index.index->buildIndex();
    flann_index.seconds = timer.ElapsedSeconds();
  }
  flann::SearchParams params(static_cast<int>(state.range(1)));
  params.cores = 1;
  std::vector<float> query(db.dimension());
  RunQueries(state, Queries(state.range(2)), true,
             [&](const std::vector<float>& histogram) -> int64_t {
               std::copy(histogram.begin(), histogram.end(), query.begin());
               const flann::Matrix<float> queries(query.data(), 1, db.dimension());
               size_t index_out = 0;
               float distance_out = 0;
               flann::Matrix<size_t> indices(&index_out, 1, 1);
               flann::Matrix<float> distances(&distance_out, 1, 1);
               flann_index.index->knnSearch(queries, indices, distances, 1, params);
               return static_cast<int64_t>(index_out);
             });
  state.counters["build_s"] = flann_index.seconds;
}
BENCHMARK(BM_FlannChiSquare)
    ->ArgNames({"trees", "checks", "noise"})
    ->ArgsProduct({{4}, {64, 256, 1024}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// One 960-bin distance (argument: DistanceType).
void BM_Distance(benchmark::State& state) {
  const auto type = static_cast<DistanceType>(state.range(0));
  const Bins a = SharedDatabase()->histogram(0);
  const Bins b = SharedDatabase()->histogram(1);
  for (auto _ : state) benchmark::DoNotOptimize(ComputeDistance(type, a, b));
  state.SetLabel(std::string(DistanceName(type)));
}
BENCHMARK(BM_Distance)->DenseRange(0, 4);

}  // namespace
}  // namespace evalrun
