// Preprocessing cost per 640x480 view, step by step (src/preprocess):
//   RenderTableScene       Renderer::RenderScene of the banana on the table (for reference)
//   BackProject            depth image -> organized cloud (table scene, every pixel)
//   SegmentScene           RANSAC table removal + organized Euclidean clustering
//   IntegralNormals/...    the object's points with normals: banana views at 0.8 m (training
//                          views), the banana on the table (segmented test view), and every
//                          point of the table scene (the worst case: ~300k points)
//   StatisticalOutliers, SmallClusters, VoxelDownsample, KnnNormals (PCL, for comparison)
//                          on the banana's points
//   MlsFar                 MLS up-sampling of a box 3 m away (the large-object case)
//   Preprocess             segmentation + outliers + normals on the table view
// Counters: median_ms (per view) and points (input points of the step).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "dataset/primitives.h"
#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "preprocess/filters.h"
#include "preprocess/mls.h"
#include "preprocess/normals.h"
#include "preprocess/pipeline.h"
#include "preprocess/segmentation.h"
#include "preprocess/table_scene.h"
#include "preprocess/test_scenes.h"
#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/timer.h"

namespace evalrun {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Fixture {
  std::unique_ptr<Renderer> renderer;
  ObjectModel table;
  ObjectModel far_box;
  std::vector<RenderedView> banana_views;  // alone, 0.8 m
  std::vector<Cloud> banana_clouds;
  std::vector<testing::TableView> table_views;  // banana on the table
  std::vector<PointSet> banana_points;          // with normals
  PointSet far_points;                          // the box at 3 m, with normals
};

const Fixture& Data() {
  static const Fixture* fixture = [] {
    auto* f = new Fixture;
    f->renderer = CreateOsmesaRenderer(Intrinsics{});
    f->table = MakeTable(TableOptions{});
    const ObjectModel& banana = testing::Banana();
    const Eigen::Vector3d c = banana.mesh.Bounds().center().cast<double>();
    const Pose centred(Eigen::Matrix3d::Identity(), -c);
    for (int i = 0; i < 12; ++i) {
      const ViewPoint vp{i * 30 * kDeg, (10 + 5 * (i % 6)) * kDeg, 0.8, 0};
      RenderedView view;
      f->renderer->Render(banana, CamFromModelForView(vp) * centred, Lighting{}, &view);
      f->banana_clouds.push_back(BackProject(view));
      f->banana_points.push_back(ExtractPointsWithNormals(f->banana_clouds.back(), view.mask,
                                                          view.intrinsics, NormalOptions{}));
      f->banana_views.push_back(std::move(view));
      testing::TableView table_view;
      testing::RenderTableView(*f->renderer, banana, f->table, Eigen::Matrix3d::Identity(),
                               {i * 30 * kDeg, (35 + 3 * (i % 6)) * kDeg, 0.8, 0}, &table_view);
      f->table_views.push_back(std::move(table_view));
    }
    f->far_box =
        testing::PrimitiveObject("box", MakeBox(Eigen::Vector3d(0.4, 0.3, 0.5)), {180, 60, 40});
    RenderedView far;
    f->renderer->Render(f->far_box, CamFromModelForView({0.5, 20 * kDeg, 3.0, 0}), Lighting{},
                        &far);
    f->far_points =
        ExtractPointsWithNormals(BackProject(far), far.mask, far.intrinsics, NormalOptions{});
    return f;
  }();
  return *fixture;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Runs `step(i)` on view i of `count` in turn; `step` returns the step's input point count.
template <typename Step>
void Run(benchmark::State& state, size_t count, const Step& step) {
  std::vector<double> ms;
  size_t points = 0, i = 0;
  for (auto _ : state) {
    const Timer timer;
    points += step(i++ % count);
    ms.push_back(timer.ElapsedMs());
  }
  state.counters["median_ms"] = Median(ms);
  state.counters["points"] = static_cast<double>(points) / std::max<size_t>(1, ms.size());
}

void BM_RenderTableScene(benchmark::State& state) {
  const Fixture& f = Data();
  RenderedView view;
  std::vector<uint8_t> ids;
  Run(state, f.table_views.size(), [&](size_t i) {
    f.renderer->RenderScene(f.table_views[i].scene.objects, 0, Lighting{}, &view, &ids);
    benchmark::DoNotOptimize(view.depth.data());
    return view.CountMaskPixels();
  });
}
BENCHMARK(BM_RenderTableScene);

void BM_BackProject(benchmark::State& state) {
  const Fixture& f = Data();
  Cloud cloud;
  Run(state, f.table_views.size(), [&](size_t i) {
    BackProject(f.table_views[i].view, &cloud);
    benchmark::DoNotOptimize(cloud.xyz.data());
    return cloud.valid_count;
  });
}
BENCHMARK(BM_BackProject);

void BM_SegmentScene(benchmark::State& state) {
  const Fixture& f = Data();
  SegmentationOptions options;
  options.enabled = true;
  Run(state, f.table_views.size(), [&](size_t i) {
    const SceneSegmentation s = SegmentScene(f.table_views[i].cloud, options);
    benchmark::DoNotOptimize(s.mask.data());
    return f.table_views[i].cloud.valid_count;
  });
}
BENCHMARK(BM_SegmentScene);

void BM_IntegralNormals_BananaAlone(benchmark::State& state) {
  const Fixture& f = Data();
  Run(state, f.banana_views.size(), [&](size_t i) {
    const PointSet p = ExtractPointsWithNormals(f.banana_clouds[i], f.banana_views[i].mask,
                                                f.banana_views[i].intrinsics, NormalOptions{});
    benchmark::DoNotOptimize(p.normals.data());
    return p.size();
  });
}
BENCHMARK(BM_IntegralNormals_BananaAlone);

void BM_IntegralNormals_BananaOnTable(benchmark::State& state) {
  const Fixture& f = Data();
  Run(state, f.table_views.size(), [&](size_t i) {
    const testing::TableView& t = f.table_views[i];
    const PointSet p =
        ExtractPointsWithNormals(t.cloud, t.view.mask, t.view.intrinsics, NormalOptions{});
    benchmark::DoNotOptimize(p.normals.data());
    return p.size();
  });
}
BENCHMARK(BM_IntegralNormals_BananaOnTable);

void BM_IntegralNormals_WholeTableScene(benchmark::State& state) {
  const Fixture& f = Data();
  Run(state, f.table_views.size(), [&](size_t i) {
    const testing::TableView& t = f.table_views[i];
    const PointSet p = ExtractPointsWithNormals(t.cloud, {}, t.view.intrinsics, NormalOptions{});
    benchmark::DoNotOptimize(p.normals.data());
    return p.size();
  });
}
BENCHMARK(BM_IntegralNormals_WholeTableScene);

void BM_StatisticalOutliers(benchmark::State& state) {
  const Fixture& f = Data();
  OutlierOptions options;
  options.enabled = true;
  Run(state, f.banana_points.size(), [&](size_t i) {
    const PointSet p = RemoveStatisticalOutliers(f.banana_points[i], options);
    benchmark::DoNotOptimize(p.xyz.data());
    return f.banana_points[i].size();
  });
}
BENCHMARK(BM_StatisticalOutliers);

void BM_SmallClusters(benchmark::State& state) {
  const Fixture& f = Data();
  ClusterFilterOptions options;
  options.enabled = true;
  Run(state, f.banana_points.size(), [&](size_t i) {
    const PointSet p = RemoveSmallClusters(f.banana_points[i], options);
    benchmark::DoNotOptimize(p.xyz.data());
    return f.banana_points[i].size();
  });
}
BENCHMARK(BM_SmallClusters);

void BM_VoxelDownsample(benchmark::State& state) {
  const Fixture& f = Data();
  VoxelOptions options;
  options.enabled = true;
  Run(state, f.banana_points.size(), [&](size_t i) {
    const PointSet p = VoxelDownsample(f.banana_points[i], options);
    benchmark::DoNotOptimize(p.xyz.data());
    return f.banana_points[i].size();
  });
}
BENCHMARK(BM_VoxelDownsample);

void BM_KnnNormals(benchmark::State& state) {
  const Fixture& f = Data();
  Run(state, f.banana_points.size(), [&](size_t i) {
    PointSet p = f.banana_points[i];
    EstimateNormals(NormalOptions{}, &p);
    benchmark::DoNotOptimize(p.normals.data());
    return f.banana_points[i].size();
  });
}
BENCHMARK(BM_KnnNormals);

void BM_MlsFar(benchmark::State& state) {
  const Fixture& f = Data();
  MlsOptions options;
  options.enabled = true;
  size_t output = 0;
  Run(state, 1, [&](size_t) {
    const PointSet p = UpsampleMls(f.far_points, options);
    output = p.size();
    return f.far_points.size();
  });
  state.counters["output_points"] = static_cast<double>(output);
}
BENCHMARK(BM_MlsFar)->Unit(benchmark::kMillisecond);

void BM_Preprocess(benchmark::State& state) {
  const Fixture& f = Data();
  PreprocessOptions options;
  options.segmentation.enabled = true;
  options.outliers.enabled = true;
  Run(state, f.table_views.size(), [&](size_t i) {
    const testing::TableView& t = f.table_views[i];
    const PointSet p = Preprocess(t.cloud, {}, t.view.intrinsics, options);
    benchmark::DoNotOptimize(p.normals.data());
    return t.cloud.valid_count;
  });
}
BENCHMARK(BM_Preprocess);

}  // namespace
}  // namespace evalrun
