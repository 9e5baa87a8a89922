// Cost of pose refinement, verification and the Scaling Series search on one core.
//   pose_bench [--benchmark_filter=Refine]
// Model: a 10 x 6 x 4 cm box, 5000 surface points (PoseModel). Observed: the camera-facing half
// of a denser sample at 0.7 m (about 3000 points; refinement uses 1000 of them). Refine args:
// method (1 = ICP, 2 = point-to-plane), then 0 = converge from 5 degrees / 10 mm (default
// options), 1 = exactly 30 iterations from there (convergence_mm = 0: the brief's worst case).

#include <benchmark/benchmark.h>

#include <string>

#include "dataset/primitives.h"
#include "geometry/test_shapes.h"
#include "pose/estimate.h"
#include "pose/scaling_series.h"

namespace evalrun {
namespace {

ObjectModel Box() {
  ObjectModel object;
  object.id = "box";
  object.mesh = MakeBox(Eigen::Vector3d(0.10, 0.06, 0.04));
  return object;
}

const Pose kTruth(test::Rot(35, Eigen::Vector3d(1, 0.6, 0.2)), Eigen::Vector3d(0.03, -0.02, 0.7));
const Pose kStart(test::Rot(5, Eigen::Vector3d(0.3, -1, 0.5)) * kTruth.rotation,
                  kTruth.translation + Eigen::Vector3d(1, 1, -1).normalized() * 0.01);

PointSet View() {
  const PoseModel dense(Box(), 6000, 777);
  PointSet view;
  for (size_t i = 0; i < dense.size(); ++i) {
    const Eigen::Vector3d x = kTruth * dense.points()[i].cast<double>();
    if ((kTruth.rotation * dense.normals()[i].cast<double>()).dot(x) < 0)
      view.xyz.push_back(x.cast<float>());
  }
  return view;
}

void BM_PoseModelBuild(benchmark::State& state) {
  const ObjectModel box = Box();
  for (auto _ : state)
    benchmark::DoNotOptimize(PoseModel(box, static_cast<size_t>(state.range(0)), 1));
}
BENCHMARK(BM_PoseModelBuild)->Arg(5000)->Unit(benchmark::kMillisecond);

void BM_Refine(benchmark::State& state) {
  const PoseModel model(Box(), 5000, 1);
  const PointSet observed = View();
  RefineOptions options;
  options.method = static_cast<RefineMethod>(state.range(0));
  options.max_time_ms = 1e6;
  if (state.range(1) == 1) options.convergence_mm = 0;
  RefineResult result;
  for (auto _ : state)
    benchmark::DoNotOptimize(result = RefinePose(observed, model, kStart, options));
  state.counters["iterations"] = result.iterations;
  state.counters["rmse_mm"] = result.rmse_mm;
}
BENCHMARK(BM_Refine)->ArgsProduct({{1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_Verify(benchmark::State& state) {
  const PoseModel model(Box(), 5000, 1);
  const PointSet observed = View();
  const Pose pose = state.range(0) ? kStart : kTruth;
  for (auto _ : state) benchmark::DoNotOptimize(VerifyPose(observed, model, pose, VerifyOptions()));
  state.counters["points"] = static_cast<double>(observed.size());
}
BENCHMARK(BM_Verify)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Scaling Series (scaling_series.h) on the same box view from its centroid, orientation
// unknown, default options (1,500 particles x 17 weighings x 120 points); the distance field
// it reads (4 mm cells, 10 cm margin) is built once per object per run.
void BM_DistanceFieldBuild(benchmark::State& state) {
  const PoseModel model(Box(), 5000, 1);
  for (auto _ : state) benchmark::DoNotOptimize(DistanceField(model, 0.004, 0.1, 1));
}
BENCHMARK(BM_DistanceFieldBuild)->Unit(benchmark::kMillisecond);

void BM_ScalingSeries(benchmark::State& state) {
  const PoseModel model(Box(), 5000, 1);
  const DistanceField field(model, 0.004, 0.1, 1);
  const PointSet observed = View();
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& p : observed.xyz) centroid += p;
  centroid /= static_cast<float>(observed.size());
  ScalingSeriesResult result;
  uint64_t seed = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(result = EstimateScalingSeries(observed.xyz, centroid, field,
                                                            ScalingSeriesOptions{}, ++seed));
  state.counters["evaluations"] = static_cast<double>(result.evaluations);
}
BENCHMARK(BM_ScalingSeries)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace evalrun
