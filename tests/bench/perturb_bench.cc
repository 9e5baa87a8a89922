// Cost of each perturbation on a rendered 640x480 view (the target is <= 1 ms each).
//   perturb_bench [--benchmark_filter=occlusion]
// Scenes: 0 = sphere_white at 0.4 m (~13k object pixels, a typical test view),
//         1 = plane_white face-on at 0.25 m (~60k object pixels, a close-up),
//         2 = scene 0 after `illumination` at 50 lux (noise over the whole image: the worst case
//             for blur, which skips black areas).
// Only Apply is timed (manual time); restoring the view before each run is not, which is why
// the iteration count is fixed (a time target would restore the view millions of times for the
// cheap ones).
// Counters: object_px (pixels of the object in the scene).

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/view_sampling.h"
#include "perturb/perturbation.h"
#include "perturb/test_views.h"
#include "util/timer.h"

namespace evalrun {
namespace {

const RenderedView& Scene(int index) {
  static const std::vector<RenderedView>* scenes = [] {
    auto* s = new std::vector<RenderedView>;
    s->push_back(
        testing::RenderPrimitive("sphere_white", CamFromModelForView(ViewPoint{0.3, 0.4, 0.4, 0})));
    s->push_back(testing::RenderPrimitive("plane_white", testing::FacingPlane(0.25)));
    RenderedView noisy = (*s)[0];
    PerturbationRecord record;
    Rng rng(1);
    CreatePerturbationChain(nlohmann::json::parse(R"([{"type": "illumination", "lux": 50}])"))
        .Apply(&noisy, &record, rng);
    s->push_back(noisy);
    return s;
  }();
  return (*scenes)[index];
}

void BM_Perturbation(benchmark::State& state, const std::string& json) {
  const PerturbationChain chain = CreatePerturbationChain(nlohmann::json::parse(json));
  const Perturbation& perturbation = chain[0];
  const RenderedView& clean = Scene(static_cast<int>(state.range(0)));
  RenderedView view = clean;
  PerturbationRecord record;
  Rng rng(42);
  for (auto _ : state) {
    view.intrinsics = clean.intrinsics;
    view.rgb.assign(clean.rgb.begin(), clean.rgb.end());
    view.depth.assign(clean.depth.begin(), clean.depth.end());
    view.mask.assign(clean.mask.begin(), clean.mask.end());
    view.x_begin = clean.x_begin;
    view.x_end = clean.x_end;
    view.y_begin = clean.y_begin;
    view.y_end = clean.y_end;
    Timer timer;
    perturbation.Apply(&view, &record, rng);
    state.SetIterationTime(timer.ElapsedSeconds());
    benchmark::DoNotOptimize(view.rgb.data());
  }
  state.counters["object_px"] = static_cast<double>(clean.CountMaskPixels());
}

// The copy a runner makes when it perturbs a copy of the renderer's view.
void BM_ChainCopy(benchmark::State& state) {
  const PerturbationChain chain;
  const RenderedView& clean = Scene(0);
  RenderedView out;
  PerturbationRecord record;
  Rng rng(42);
  for (auto _ : state) {
    chain.Apply(clean, &out, &record, rng);
    benchmark::DoNotOptimize(out.rgb.data());
  }
}

void BM_BeforeRender(benchmark::State& state, const std::string& json) {
  const PerturbationChain chain = CreatePerturbationChain(nlohmann::json::parse(json));
  PerturbationRecord record;
  Rng rng(42);
  for (auto _ : state) {
    RenderSetup setup;
    setup.cam_from_model = CamFromModelForView(ViewPoint{});
    chain.BeforeRender(&setup, &record, rng);
    benchmark::DoNotOptimize(setup.lighting.ambient.data());
  }
}

#define EVALRUN_PERTURB_BENCH(label, json)                     \
  BENCHMARK_CAPTURE(BM_Perturbation, label, std::string(json)) \
      ->Arg(0)                                                 \
      ->Arg(1)                                                 \
      ->Arg(2)                                                 \
      ->UseManualTime()                                        \
      ->Iterations(300)                                        \
      ->Unit(benchmark::kMillisecond)

EVALRUN_PERTURB_BENCH(none, R"([{"type": "none"}])");
EVALRUN_PERTURB_BENCH(depth_noise, R"([{"type": "depth_noise", "sigma_mm": 2}])");
EVALRUN_PERTURB_BENCH(kinect_noise, R"([{"type": "kinect_noise"}])");
EVALRUN_PERTURB_BENCH(kinect_noise_dropout,
                      R"([{"type": "kinect_noise", "dropout_fraction": 0.05}])");
EVALRUN_PERTURB_BENCH(occlusion_edge, R"([{"type": "occlusion", "fraction": 0.3}])");
EVALRUN_PERTURB_BENCH(occlusion_box_tilted,
                      R"([{"type": "occlusion", "fraction": 0.3, "shape": "box",
                           "max_tilt_deg": 30}])");
EVALRUN_PERTURB_BENCH(illumination, R"([{"type": "illumination", "lux": 50}])");
EVALRUN_PERTURB_BENCH(gain, R"([{"type": "gain", "factor": 1.5}])");
EVALRUN_PERTURB_BENCH(gamma, R"([{"type": "gamma", "gamma": 2.2}])");
EVALRUN_PERTURB_BENCH(hue_shift, R"([{"type": "hue_shift", "degrees": 30}])");
EVALRUN_PERTURB_BENCH(resolution, R"([{"type": "resolution", "factor": 2}])");
EVALRUN_PERTURB_BENCH(resolution_min,
                      R"([{"type": "resolution", "factor": 4, "depth_mode": "min"}])");
EVALRUN_PERTURB_BENCH(rgb_noise, R"([{"type": "rgb_noise", "sigma": 3}])");
EVALRUN_PERTURB_BENCH(rgb_noise_salt_pepper,
                      R"([{"type": "rgb_noise", "sigma": 3, "salt_pepper_fraction": 0.05}])");
EVALRUN_PERTURB_BENCH(blur_1px, R"([{"type": "blur", "sigma_px": 1}])");
EVALRUN_PERTURB_BENCH(blur_2px, R"([{"type": "blur", "sigma_px": 2}])");
EVALRUN_PERTURB_BENCH(holes, R"([{"type": "holes", "fraction": 0.2, "radius_px": 8}])");
EVALRUN_PERTURB_BENCH(flying_pixels, R"([{"type": "flying_pixels", "probability": 0.5}])");
EVALRUN_PERTURB_BENCH(jpeg_50, R"([{"type": "jpeg", "quality": 50}])");
EVALRUN_PERTURB_BENCH(outliers, R"([{"type": "outliers", "fraction": 0.05}])");
EVALRUN_PERTURB_BENCH(motion_blur_9px,
                      R"([{"type": "motion_blur", "length_px": 9, "angle_deg": 30}])");
// The corruption suite's most expensive levels (docs/corruptions.md).
EVALRUN_PERTURB_BENCH(corruption_motion_blur_5,
                      R"([{"type": "corruption", "name": "motion_blur", "severity": 5}])");
// Quality 70: a black block decodes to (1, 1, 1), the background is filled, not coded.
EVALRUN_PERTURB_BENCH(corruption_jpeg_2,
                      R"([{"type": "corruption", "name": "jpeg", "severity": 2}])");
EVALRUN_PERTURB_BENCH(corruption_jpeg_5,
                      R"([{"type": "corruption", "name": "jpeg", "severity": 5}])");
BENCHMARK(BM_ChainCopy)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BeforeRender, lighting_and_distance,
                  std::string(R"([{"type": "distance", "scale": 1.5},
                                  {"type": "light_direction", "angle_deg": 30,
                                   "random_azimuth": true},
                                  {"type": "ambient_ratio", "ratio": 0.5},
                                  {"type": "colour_temperature", "kelvin": 3000}])"))
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace evalrun
