// Render throughput on the YCB banana (15.7k triangles, 4096^2 texture), 640x480: one view is
// Render (draw + read back) + BackProject into reused buffers, as the training loop does it.
//   render_bench                             one thread, then two renderers in two threads
//   LP_NUM_THREADS=2 render_bench            llvmpipe's own rasterizer threads (the default
//                                            the renderer sets is 0; a value set here wins)
// Counters: median_ms (per view, per thread), render_ms / backproject_ms (their medians) and
// views/s (all threads together).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "render/renderer.h"
#include "render/test_objects.h"
#include "util/timer.h"

namespace evalrun {
namespace {

struct BananaScene {
  const ObjectModel& banana;
  std::vector<Pose> poses;
};

// The VCSH training grid (7 rings, 2 degree azimuth, 0.8 m) around the banana's bounding-box
// centre, every 3rd view: 420 poses that cover every side.
const BananaScene& Scene() {
  static const BananaScene* scene = [] {
    auto* s = new BananaScene{testing::Banana(), {}};
    const Eigen::Vector3d centre = s->banana.mesh.Bounds().center().cast<double>();
    const Pose model_from_centred(Eigen::Matrix3d::Identity(), -centre);
    const std::vector<ViewPoint> grid = GridViews(GridViewOptions{});
    for (size_t i = 0; i < grid.size(); i += 3) {
      s->poses.push_back(CamFromModelForView(grid[i]) * model_from_centred);
    }
    return s;
  }();
  return *scene;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

void BM_BananaView(benchmark::State& state) {
  const BananaScene& scene = Scene();
  // Per thread: with ->Threads(2) each benchmark thread has its own renderer and context.
  auto renderer = CreateOsmesaRenderer(Intrinsics{});
  const Lighting lighting;
  RenderedView view;
  Cloud cloud;
  // Warm-up outside the timed loop: upload, shader compilation, first-touch of the buffers.
  for (int i = 0; i < 3; ++i) {
    renderer->Render(scene.banana, scene.poses[i], lighting, &view);
    BackProject(view, &cloud);
  }
  std::vector<double> total_ms, render_ms, backproject_ms;
  size_t next = static_cast<size_t>(state.thread_index()) * 7;  // threads on different views
  size_t points = 0;
  for (auto _ : state) {
    const Pose& pose = scene.poses[next++ % scene.poses.size()];
    Timer timer;
    renderer->Render(scene.banana, pose, lighting, &view);
    const double t_render = timer.ElapsedMs();
    BackProject(view, &cloud);
    const double t_total = timer.ElapsedMs();
    benchmark::DoNotOptimize(cloud.xyz.data());
    points += cloud.valid_count;
    render_ms.push_back(t_render);
    backproject_ms.push_back(t_total - t_render);
    total_ms.push_back(t_total);
  }
  const auto per_thread = benchmark::Counter::kAvgThreads;
  state.counters["median_ms"] = benchmark::Counter(Median(total_ms), per_thread);
  state.counters["render_ms"] = benchmark::Counter(Median(render_ms), per_thread);
  state.counters["backproject_ms"] = benchmark::Counter(Median(backproject_ms), per_thread);
  state.counters["points"] = benchmark::Counter(
      static_cast<double>(points) / std::max<size_t>(1, total_ms.size()), per_thread);
  state.counters["views/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BananaView)->Threads(1)->Threads(2)->UseRealTime()->MinTime(3.0);

}  // namespace
}  // namespace evalrun
