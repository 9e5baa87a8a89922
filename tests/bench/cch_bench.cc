// Cost of CCH (Ekvall, Hoffmann, Kragic 2003) on one core: the window search over a 640 x 480
// scene (the target: <= 50 ms), the X-Y histogram search, one view's histograms, the
// k-means palette, and the yaw vote (target: <= 5 ms).
//   cch_bench [--benchmark_filter=Search]
// Images are synthetic: a 160 x 160 object of 12 px squares of eight colours with per-pixel
// noise (so a palette of 50 is used), in clutter of 16 px blocks of random colours.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "descriptors/cch.h"
#include "descriptors/cch_search.h"
#include "descriptors/xy_histogram.h"
#include "pose/yaw_vote.h"

namespace evalrun {
namespace {

constexpr int kObjectSize = 160;

void Paint(RenderedView* view, int x, int y, int r, int g, int b, bool object) {
  const size_t p = static_cast<size_t>(y) * view->width() + x;
  view->rgb[3 * p] = static_cast<uint8_t>(std::clamp(r, 0, 255));
  view->rgb[3 * p + 1] = static_cast<uint8_t>(std::clamp(g, 0, 255));
  view->rgb[3 * p + 2] = static_cast<uint8_t>(std::clamp(b, 0, 255));
  view->mask[p] = object ? 255 : 0;
}

RenderedView Blank(int width, int height) {
  RenderedView view;
  view.intrinsics.width = width;
  view.intrinsics.height = height;
  view.rgb.assign(static_cast<size_t>(width) * height * 3, 0);
  view.mask.assign(static_cast<size_t>(width) * height, 0);
  return view;
}

void PasteObject(RenderedView* view, int x0, int y0, uint64_t seed) {
  static const int colours[8][3] = {{230, 120, 20}, {20, 110, 60},  {240, 230, 200}, {30, 30, 30},
                                    {160, 40, 150}, {70, 160, 230}, {200, 200, 40},  {120, 60, 30}};
  std::mt19937_64 rng(seed);
  for (int y = 0; y < kObjectSize; ++y) {
    for (int x = 0; x < kObjectSize; ++x) {
      const int* c = colours[((x / 12) * 7 + (y / 12) * 3 + ((x / 12) * (y / 12)) % 5) % 8];
      const int n = static_cast<int>(rng() % 31) - 15;
      Paint(view, x0 + x, y0 + y, c[0] + n, c[1] - n, c[2] + n / 2, true);
    }
  }
}

RenderedView TrainingView() {
  RenderedView view = Blank(320, 240);
  PasteObject(&view, 60, 40, 1);
  return view;
}

RenderedView Scene() {
  RenderedView view = Blank(640, 480);
  std::mt19937_64 rng(9);
  for (int by = 0; by < 480; by += 16) {
    for (int bx = 0; bx < 640; bx += 16) {
      const int r = static_cast<int>(rng() % 256), g = static_cast<int>(rng() % 256),
                b = static_cast<int>(rng() % 256);
      for (int y = by; y < by + 16; ++y)
        for (int x = bx; x < bx + 16; ++x) Paint(&view, x, y, r, g, b, false);
    }
  }
  PasteObject(&view, 300, 200, 2);
  return view;
}

// A fitted descriptor of `objects` objects (the same training view under several names).
std::shared_ptr<const Descriptor> Fitted(const RenderedView& train, int objects,
                                         const std::string& type = "cch") {
  std::vector<Observation> observations(static_cast<size_t>(objects));
  std::vector<const Observation*> pointers;
  for (int o = 0; o < objects; ++o) {
    observations[o].view = &train;
    observations[o].training_object = "object" + std::to_string(o);
    observations[o].id = observations[o].training_object + "/train/0";
    pointers.push_back(&observations[o]);
  }
  return CreateDescriptor({{"type", type}})->Fit(pointers);
}

const RenderedView& SharedTraining() {
  static const RenderedView* view = new RenderedView(TrainingView());
  return *view;
}
const RenderedView& SharedScene() {
  static const RenderedView* view = new RenderedView(Scene());
  return *view;
}

// Args: number of reference histograms (the paper: 1-2 per object; 70 = every training yaw).
void BM_SearchCch(benchmark::State& state) {
  const auto cch = Fitted(SharedTraining(), 1);
  const CchModel& model = *CchModelOf(*cch);
  const std::vector<std::vector<float>> references(static_cast<size_t>(state.range(0)),
                                                   model.TrainingSignature(SharedTraining(), 0));
  for (auto _ : state) {
    const CchSearchResult result = SearchCch(model, 0, ImageOf(SharedScene()), references);
    benchmark::DoNotOptimize(result.candidates.data());
  }
}
BENCHMARK(BM_SearchCch)->Arg(1)->Arg(2)->Arg(70)->Unit(benchmark::kMillisecond);

void BM_SearchXyHistogram(benchmark::State& state) {
  const auto xy = Fitted(SharedTraining(), 1, "xy_histogram");
  const XyHistogramModel& model = *XyHistogramModelOf(*xy);
  const std::vector<std::vector<float>> references(static_cast<size_t>(state.range(0)),
                                                   model.TrainingSignature(SharedTraining(), 0));
  for (auto _ : state) {
    const CchSearchResult result = SearchXyHistogram(model, 0, ImageOf(SharedScene()), references);
    benchmark::DoNotOptimize(result.candidates.data());
  }
}
BENCHMARK(BM_SearchXyHistogram)->Arg(1)->Arg(70)->Unit(benchmark::kMillisecond);

// One training view's CCH (all pairs over 160 x 160 object pixels).
void BM_CchTrainingView(benchmark::State& state) {
  const auto cch = Fitted(SharedTraining(), 1);
  Observation o;
  o.view = &SharedTraining();
  o.id = "object0/train/0";
  o.training_object = "object0";
  for (auto _ : state) benchmark::DoNotOptimize(cch->Compute(o).histograms.data());
}
BENCHMARK(BM_CchTrainingView)->Unit(benchmark::kMillisecond);

// A query over the 160 x 160 mask (d_max pairs), one block per object. Args: objects.
void BM_CchQuery(benchmark::State& state) {
  const auto cch = Fitted(SharedTraining(), static_cast<int>(state.range(0)));
  Observation o;
  o.view = &SharedTraining();
  o.id = "object0/test/0";
  for (auto _ : state) benchmark::DoNotOptimize(cch->Compute(o).histograms.data());
}
BENCHMARK(BM_CchQuery)->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond);

// The cropped window the yaw vote describes: a 160 x 160 window's block of one object.
void BM_CchWindowBlock(benchmark::State& state) {
  const auto cch = Fitted(SharedTraining(), 1);
  const CchModel& model = *CchModelOf(*cch);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        model.WindowQueryBlock(ImageOf(SharedScene()), {300, 460, 200, 360}, 0).data());
}
BENCHMARK(BM_CchWindowBlock)->Unit(benchmark::kMillisecond);

// Fit: k-means++ and Lloyd over 20,000 colours into 50 (one object).
void BM_FitPalette(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Fitted(SharedTraining(), 1).get());
}
BENCHMARK(BM_FitPalette)->Unit(benchmark::kMillisecond);

// The yaw vote over N = 70 training yaws. Args: sigma in degrees (0 = winner-takes-all).
void BM_EstimateYaw(benchmark::State& state) {
  std::vector<double> yaws, mu;
  std::mt19937_64 rng(4);
  for (int i = 0; i < 70; ++i) {
    yaws.push_back(2 * M_PI * i / 70);
    mu.push_back(0.3 + 0.4 * std::exp(-std::pow(std::sin(yaws.back() / 2 - 0.3), 2) * 20) +
                 0.05 * static_cast<double>(rng() % 100) / 100);
  }
  YawVoteOptions options;
  options.sigma_deg = static_cast<double>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(EstimateYaw(mu, yaws, options).best.yaw_rad);
}
BENCHMARK(BM_EstimateYaw)->Arg(0)->Arg(2)->Arg(5)->Arg(30)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace evalrun
