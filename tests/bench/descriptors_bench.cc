// Per-view time of each registered descriptor on rendered primitive views of about 2,000
// points (an 8 cm object at 1.15 m), normals precomputed as the pipeline shares them; and, for
// reference, PCL's own ESFEstimation and GRSDEstimation on the same points.
//
//   build/tests/descriptors/descriptors_bench --benchmark_filter=esf

#include <map>
#include <string>

#include <benchmark/benchmark.h>
#include <pcl/features/esf.h>
#include <pcl/features/grsd.h>
#include <pcl/search/kdtree.h>

#include "descriptors/descriptor.h"
#include "descriptors/test_clouds.h"

namespace evalrun::descriptors_testing {
namespace {

const char* const kObjects[] = {"cube_red", "sphere_red", "cylinder_red", "torus_red"};

const Observation& View(const std::string& object_id) {
  return CachedObservation(object_id, ViewPoint{0.5, 0.6, 1.15, 0.0});
}

void BM_Describe(benchmark::State& state, const std::string& type, const std::string& object) {
  Document document;
  document.path = "bench";
  const auto descriptor = CreateDescriptor({{"type", type}}, "descriptor", document);
  const Observation& view = View(object);
  size_t histograms = 0;
  for (auto _ : state) {
    const Signature signature = descriptor->Compute(view);
    histograms = signature.histograms.size();
    benchmark::DoNotOptimize(signature.histograms.data());
  }
  state.counters["points"] = static_cast<double>(view.points.size());
  state.counters["histograms"] = static_cast<double>(histograms);
}

struct PclInput {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::Normal>::Ptr normals{new pcl::PointCloud<pcl::Normal>};
};

PclInput ToPcl(const Observation& view) {
  PclInput input;
  for (size_t i = 0; i < view.points.size(); ++i) {
    const Eigen::Vector3f& p = view.points.xyz[i];
    const Eigen::Vector3f& n = view.points.normals[i];
    input.xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    input.normals->push_back(pcl::Normal(n.x(), n.y(), n.z()));
  }
  return input;
}

// PCL's ESFEstimation as is (rand() after srand(time())): the speed ours is held to.
void BM_PclEsf(benchmark::State& state, const std::string& object) {
  const PclInput input = ToPcl(View(object));
  for (auto _ : state) {
    pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
    esf.setInputCloud(input.xyz);
    pcl::PointCloud<pcl::ESFSignature640> out;
    esf.compute(out);
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_PclGrsd(benchmark::State& state, const std::string& object) {
  const PclInput input = ToPcl(View(object));
  for (auto _ : state) {
    pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21> grsd;
    grsd.setInputCloud(input.xyz);
    grsd.setInputNormals(input.normals);
    grsd.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    grsd.setRadiusSearch(0.025);
    pcl::PointCloud<pcl::GRSDSignature21> out;
    grsd.compute(out);
    benchmark::DoNotOptimize(out.data());
  }
}

void RegisterAll() {
  for (const std::string& type : DescriptorNames()) {
    // The image descriptors describe rendered views with fitted palettes: cch_bench.cc.
    if (type == "cch" || type == "xy_histogram") continue;
    for (const char* object : kObjects) {
      benchmark::RegisterBenchmark((type + "/" + object).c_str(), BM_Describe, type,
                                   std::string(object))
          ->Unit(benchmark::kMillisecond);
    }
  }
  for (const char* object : kObjects) {
    benchmark::RegisterBenchmark((std::string("pcl_esf/") + object).c_str(), BM_PclEsf,
                                 std::string(object))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("pcl_grsd/") + object).c_str(), BM_PclGrsd,
                                 std::string(object))
        ->Unit(benchmark::kMillisecond);
  }
}

// Registered at start-up (the descriptor registry is a function-local static, so it is ready);
// the shared bench_main.cc runs them.
const bool kRegistered = (RegisterAll(), true);

}  // namespace
}  // namespace evalrun::descriptors_testing
