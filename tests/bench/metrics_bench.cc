// Cost of the model-point metrics on one core.
//   metrics_bench [--benchmark_filter=AddS]
// Model: a random sample of a cylinder's surface (r 3 cm, h 12 cm), N points. Poses against a
// fixed truth: 0 = near (1 degree, 2 mm: a refined estimate), 1 = off (10 degrees, 2 cm),
// 2 = wrong (90 degrees, 10 cm: the queries lie far from the model, the k-d tree's worst case).

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "geometry/point_index.h"
#include "geometry/test_shapes.h"
#include "metrics/model_distance.h"
#include "metrics/score.h"

namespace evalrun {
namespace {

std::vector<Eigen::Vector3f> Cylinder(int count) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3f> points;
  const double r = 0.03, h = 0.12;
  const double side = 2 * M_PI * r * h, cap = M_PI * r * r;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * u(rng);
    if (u(rng) * (side + 2 * cap) < side) {
      points.emplace_back(r * std::cos(a), r * std::sin(a), h * (u(rng) - 0.5));
    } else {
      const double rho = r * std::sqrt(u(rng));
      points.emplace_back(rho * std::cos(a), rho * std::sin(a), u(rng) < 0.5 ? -h / 2 : h / 2);
    }
  }
  return points;
}

const Pose kTruth(test::Rot(30, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(0.05, -0.02, 0.8));

Pose Estimate(int which) {
  const double deg[] = {1, 10, 90};
  const double mm[] = {2, 20, 100};
  return Pose(kTruth.rotation * test::Rot(deg[which], Eigen::Vector3d(1, -1, 0.5)),
              kTruth.translation + Eigen::Vector3d(mm[which], 0, 0) / 1000.0);
}

void BM_PointIndexBuild(benchmark::State& state) {
  const auto points = Cylinder(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(PointIndex(points));
}
BENCHMARK(BM_PointIndexBuild)->Arg(2000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_AddAndAddS(benchmark::State& state) {
  const PointIndex index(Cylinder(static_cast<int>(state.range(0))));
  const Pose est = Estimate(static_cast<int>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(AddAndAddSMm(est, kTruth, index));
}
BENCHMARK(BM_AddAndAddS)->ArgsProduct({{2000, 10000}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

// The alternative the k-d tree replaces: every pair, Eigen column-wise.
void BM_AddSBruteForce(benchmark::State& state) {
  const auto points = Cylinder(static_cast<int>(state.range(0)));
  Eigen::Matrix3Xd model(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) model.col(i) = points[i].cast<double>();
  const Pose est_from_gt = Estimate(static_cast<int>(state.range(1))).Inverse() * kTruth;
  for (auto _ : state) {
    const Eigen::Matrix3Xd queries =
        (est_from_gt.rotation * model).colwise() + est_from_gt.translation;
    double sum = 0;
    for (Eigen::Index i = 0; i < queries.cols(); ++i)
      sum += std::sqrt((model.colwise() - queries.col(i)).colwise().squaredNorm().minCoeff());
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_AddSBruteForce)->ArgsProduct({{2000}, {0, 2}})->Unit(benchmark::kMillisecond);

void BM_ScorePose(benchmark::State& state) {
  Symmetry cylinder = Symmetry::Continuous(Eigen::Vector3d::UnitZ());
  cylinder.rotations = {test::Rot(180, Eigen::Vector3d::UnitX())};
  const MetricModel model(Cylinder(10000), cylinder);
  const Pose est = Estimate(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(ScorePose(est, kTruth, model));
}
BENCHMARK(BM_ScorePose)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_Mssd(benchmark::State& state) {
  Symmetry cylinder = Symmetry::Continuous(Eigen::Vector3d::UnitZ());
  cylinder.rotations = {test::Rot(180, Eigen::Vector3d::UnitX())};
  const MetricModel model(Cylinder(10000), state.range(0) ? cylinder : Symmetry::Cube());
  const Pose est = Estimate(1);
  for (auto _ : state) benchmark::DoNotOptimize(MssdMm(est, kTruth, model));
}
BENCHMARK(BM_Mssd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Mspd(benchmark::State& state) {
  Symmetry cylinder = Symmetry::Continuous(Eigen::Vector3d::UnitZ());
  cylinder.rotations = {test::Rot(180, Eigen::Vector3d::UnitX())};
  const MetricModel model(Cylinder(10000), state.range(0) ? cylinder : Symmetry::Cube());
  const Pose est = Estimate(1);
  for (auto _ : state) benchmark::DoNotOptimize(MspdPx(est, kTruth, model, Pinhole{}));
}
BENCHMARK(BM_Mspd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Every error of a trial, MSPD included (a view's camera), as the runner scores it.
void BM_ScorePoseWithCamera(benchmark::State& state) {
  Symmetry cylinder = Symmetry::Continuous(Eigen::Vector3d::UnitZ());
  cylinder.rotations = {test::Rot(180, Eigen::Vector3d::UnitX())};
  const MetricModel model(Cylinder(10000), cylinder);
  const Pose est = Estimate(static_cast<int>(state.range(0)));
  const Pinhole camera;
  for (auto _ : state) benchmark::DoNotOptimize(ScorePose(est, kTruth, model, &camera));
}
BENCHMARK(BM_ScorePoseWithCamera)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_ModelDiameter(benchmark::State& state) {
  const auto points = Cylinder(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(ModelDiameter(points));
}
BENCHMARK(BM_ModelDiameter)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace evalrun
