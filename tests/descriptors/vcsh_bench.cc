// VCSH per-view time against the target (<= 1 ms per 2,000-point patch, normals given):
// rendered primitive and YCB views of about 2,000 points (the descriptors_bench view: an 8 cm
// object at 1.15 m), both alpha references, and a synthetic patch of exactly N points.
//
//   build/tests/descriptors/vcsh_bench

#include <cmath>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "descriptors/test_clouds.h"
#include "descriptors/vcsh.h"

namespace evalrun::descriptors_testing {
namespace {

const char* const kObjects[] = {"cube_red", "sphere_green", "torus_purple", "mustard_bottle"};

const Observation& View(const std::string& object_id) {
  return CachedObservation(object_id, ViewPoint{0.5, 0.6, 1.15, 0.0});
}

void BM_Vcsh(benchmark::State& state, const std::string& object, VcshAlphaReference reference) {
  VcshOptions options;
  options.alpha_reference = reference;
  const auto descriptor = CreateVcsh(options);
  const Observation& view = View(object);
  for (auto _ : state) {
    const Signature signature = descriptor->Compute(view);
    benchmark::DoNotOptimize(signature.histograms.data());
  }
  state.counters["points"] = static_cast<double>(view.points.size());
}

// A bumpy coloured hemisphere of state.range(0) points facing the camera: all hues and
// saturations, so no branch of the colour code is favoured.
void BM_VcshSynthetic(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Observation view;
  view.id = "synthetic";
  for (int i = 0; i < n; ++i) {
    const float t = static_cast<float>(i) / n;
    const float phi = 2.39996f * i;  // golden angle
    const float theta = std::acos(1 - t);
    const Eigen::Vector3f normal(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                 -std::cos(theta));
    view.points.xyz.push_back(Eigen::Vector3f(0, 0, 1) + 0.05f * normal);
    view.points.normals.push_back(normal);
    view.points.rgb.push_back({static_cast<uint8_t>(i * 37), static_cast<uint8_t>(i * 101),
                               static_cast<uint8_t>(i * 13)});
  }
  const auto descriptor = CreateVcsh();
  for (auto _ : state) {
    const Signature signature = descriptor->Compute(view);
    benchmark::DoNotOptimize(signature.histograms.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_VcshSynthetic)->Arg(2000)->Arg(20000)->Unit(benchmark::kMicrosecond);

void RegisterAll() {
  for (const char* object : kObjects) {
    benchmark::RegisterBenchmark((std::string("vcsh_viewpoint_vs_normal/") + object).c_str(),
                                 BM_Vcsh, std::string(object),
                                 VcshAlphaReference::kViewpointVsNormal)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((std::string("vcsh_normal_vs_offset/") + object).c_str(), BM_Vcsh,
                                 std::string(object), VcshAlphaReference::kNormalVsOffset)
        ->Unit(benchmark::kMicrosecond);
  }
}

const bool kRegistered = (RegisterAll(), true);

}  // namespace
}  // namespace evalrun::descriptors_testing
