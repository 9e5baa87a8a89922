// VOSCH family timing: per view, including voxelisation, normals and RSD, on rendered
// primitives at 0.75 m (about 4,600 points, the paper's average cluster: 0.26 s = 57 us/point;
// the target: 5 us/point); and LSM / SVM classification of one histogram against 49
// and 63 objects (the paper: 0.1 ms LSM, under 50 ms SVM).
//
//   build/tests/descriptors/vosch_bench --benchmark_filter=vosch

#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "descriptors/c3hlac.h"
#include "descriptors/descriptor.h"
#include "descriptors/test_clouds.h"
#include "match/classifier.h"
#include "util/random.h"

namespace evalrun::descriptors_testing {
namespace {

const Observation& View(const std::string& object_id) {
  return CachedObservation(object_id, ViewPoint{0.5, 0.6, 0.75, 0.0});
}

void BM_Describe(benchmark::State& state, const nlohmann::json& spec, const std::string& object) {
  Document document;
  document.path = "bench";
  const auto descriptor = CreateDescriptor(spec, "descriptor", document);
  const Observation& view = View(object);
  for (auto _ : state) {
    const Signature signature = descriptor->Compute(view);
    benchmark::DoNotOptimize(signature.histograms.data());
  }
  state.counters["points"] = static_cast<double>(view.points.size());
  state.counters["us_per_point"] = benchmark::Counter(
      static_cast<double>(view.points.size()) * 1e-6,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// `objects` objects, `views` training histograms each, of `dimension` non-negative bins.
Database RandomDatabase(int objects, int views, size_t dimension, uint64_t seed) {
  Rng rng(seed);
  Database db(dimension);
  for (int o = 0; o < objects; ++o) {
    for (int v = 0; v < views; ++v) {
      std::vector<float> h(dimension);
      for (float& x : h) x = static_cast<float>((rng() >> 40) % 1000) * (1 + o % 7);
      db.Add(h, EntryLabel{o, v, 0});
    }
  }
  return db;
}

void BM_Classify(benchmark::State& state, const std::string& method, int objects, int views,
                 size_t dimension) {
  const Database db = RandomDatabase(objects, views, dimension, 3);
  LsmOptions lsm;
  if (views > 1) {
    lsm.pca_dims = 100;
    lsm.object_dims = 10;
  }
  const auto classifier = method == "lsm" ? TrainLsm(db, lsm) : TrainSvm(db);
  const Bins query = db.histogram(db.size() / 2);
  for (auto _ : state) {
    const auto ranked = classifier->Rank(query);
    benchmark::DoNotOptimize(ranked.data());
  }
}

void RegisterAll() {
  for (const char* object : {"cube_red", "cylinder_red", "torus_red"}) {
    for (const char* type : {"vosch", "convosch", "grsd2", "c3hlac"}) {
      benchmark::RegisterBenchmark((std::string(type) + "/" + object).c_str(), BM_Describe,
                                   nlohmann::json{{"type", type}}, std::string(object))
          ->Unit(benchmark::kMillisecond);
    }
    // With the pipeline's normals instead of re-estimating them at 2 cm.
    benchmark::RegisterBenchmark(
        (std::string("vosch_shared_normals/") + object).c_str(), BM_Describe,
        nlohmann::json{{"type", "vosch"}, {"normal_radius", 0}}, std::string(object))
        ->Unit(benchmark::kMillisecond);
  }
  // The synthetic study (49 objects, one example each) and a real-data sized one (63 x 24).
  for (const char* method : {"lsm", "svm"}) {
    for (size_t dimension : {size_t{137}, size_t{1001}}) {
      benchmark::RegisterBenchmark(
          (std::string(method) + "/49x1/" + std::to_string(dimension)).c_str(), BM_Classify,
          std::string(method), 49, 1, dimension)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(
          (std::string(method) + "/63x24/" + std::to_string(dimension)).c_str(), BM_Classify,
          std::string(method), 63, 24, dimension)
          ->Unit(benchmark::kMicrosecond);
    }
  }
}

const bool kRegistered = (RegisterAll(), true);

}  // namespace
}  // namespace evalrun::descriptors_testing
