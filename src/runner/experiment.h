#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/check.h"
#include "config/document.h"
#include "descriptors/descriptor.h"
#include "geometry/view_sampling.h"
#include "match/matcher.h"
#include "metrics/score.h"
#include "perturb/perturbation.h"
#include "pose/estimate.h"
#include "preprocess/pipeline.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "runner/image_trials.h"
#include "runner/scene_composer.h"
#include "runner/scene_source.h"

namespace evalrun {

// A set of camera views per object. Degrees and metres here (configs are written by people);
// radians inside. The sampler "surface" gives whole-object observations instead of rendered
// views (surface.h): `count` per object, each the full surface sampled with `surface_points`
// points, seen by a camera at azimuth 0, elevation 0 and `distance`; they skip rendering,
// perturbation and preprocessing (and output.write_views writes none of them).
struct ViewSetOptions {
  enum class Sampler { kGrid, kFibonacci, kRandom, kSurface };
  Sampler sampler = Sampler::kGrid;
  // grid: the VCSH paper's rings (7 rings 10..70 deg, 2 deg azimuth, 0.8 m = 1,260 views).
  double first_elevation_deg = 10;
  double elevation_step_deg = 10;
  int elevation_count = 7;
  double azimuth_step_deg = 2;
  double distance = 0.8;
  // fibonacci and random
  int count = 100;
  double min_elevation_deg = -90;  // fibonacci: drop directions below this elevation
  std::vector<double> azimuth_deg{0, 360};
  std::vector<double> elevation_deg{0, 90};
  std::vector<double> roll_deg{0, 0};
  std::vector<double> distance_range{0.8, 0.8};
  // surface
  int surface_points = 5000;
  bool random_rotation = false;
  double surface_noise_mm = 0;

  template <class V>
  void VisitFields(V& v) {
    v("sampler", sampler,
      "how views are placed; surface: whole-object point sets instead of rendered views",
      {{"grid", Sampler::kGrid},
       {"fibonacci", Sampler::kFibonacci},
       {"random", Sampler::kRandom},
       {"surface", Sampler::kSurface}});
    v("first_elevation_deg", first_elevation_deg, "grid: elevation of the lowest ring, degrees");
    v("elevation_step_deg", elevation_step_deg, "grid: spacing of the rings, degrees");
    v("elevation_count", elevation_count, "grid: number of rings");
    v("azimuth_step_deg", azimuth_step_deg, "grid: azimuth spacing within a ring, degrees");
    v("distance", distance,
      "grid, fibonacci and surface: camera distance to the model origin, metres");
    v("count", count, "fibonacci, random and surface: views (observations) per object");
    v("min_elevation_deg", min_elevation_deg, "fibonacci: drop directions below this, degrees");
    v("azimuth_deg", azimuth_deg, "random: [min, max] azimuth, degrees");
    v("elevation_deg", elevation_deg, "random: [min, max] elevation, degrees");
    v("roll_deg", roll_deg, "random: [min, max] in-plane roll, degrees");
    v("distance_range", distance_range, "random: [min, max] camera distance, metres");
    v("surface_points", surface_points,
      "surface: points sampled (by area) on the whole object's surface per observation");
    v("random_rotation", random_rotation,
      "surface: turn each observation by a random rotation about the object's centre (seeded "
      "per view; the ground-truth pose includes it)");
    v("surface_noise_mm", surface_noise_mm,
      "surface: standard deviation of Gaussian noise on every coordinate, millimetres");
  }
  void Check() const;

  // The views for one object; random views draw from `rng`. Surface: `count` copies of the
  // camera at azimuth 0, elevation 0, `distance` (the rotation and the points come from
  // MakeSurfaceView, per view).
  std::vector<ViewPoint> Generate(Rng& rng) const;
  // How many views Generate returns at most (fibonacci may drop some), without making them.
  int64_t MaxCount() const;
};

struct OutputOptions {
  std::string folder;  // default results/<name>, relative to the working directory
  bool write_views = false;
  std::string cache_folder;  // default results/.cache, relative to the working directory
  bool plots = true;
  bool html = true;
  int gallery = 8;

  template <class V>
  void VisitFields(V& v) {
    v("folder", folder, "where results go (default results/<name>; --out overrides)");
    v("write_views", write_views,
      "also write every rendered view (rgb/depth/mask/cloud/view.json) under views/");
    v("cache_folder", cache_folder,
      "where trained databases are cached (default results/.cache; --cache overrides)");
    v("plots", plots, "write plots/*.svg of every numeric sweep axis");
    v("html", html,
      "write report/index.html at the end of the run: a self-contained page with the tables, "
      "plots, confusions, a failure gallery and every trial (evalrun report DIR --html)");
    v("gallery", gallery, "trials per pipeline in the HTML report's failure gallery (0: none)");
  }
  void Check() const;
};

// How sure the numbers are: the intervals and paired tests of summary.json and the tables.
struct ReportOptions {
  double confidence = 0.95;
  int bootstrap = 1000;

  template <class V>
  void VisitFields(V& v) {
    v("confidence", confidence,
      "two-sided coverage of every interval, and the level of the paired tests: 0.95 gives "
      "95 % intervals and calls a difference significant at p < 0.05");
    v("bootstrap", bootstrap,
      "resamples of the seeded bootstrap behind the intervals of medians and means of errors "
      "and times (0: none)");
  }
  void Check() const;
};

// One sweep axis: a config key and the values it takes. Keys are config key paths
// ("test.distance_range", "descriptors[0].radius") or "perturb.<type>.<option>" (the chain's
// element of that type; inserted when the chain has none). Several axes form a grid.
struct SweepAxis {
  std::string key;
  std::vector<nlohmann::json> values;
  // Keys set to the same value as `key` in every condition (training made like the test:
  // train.surface_noise_mm with test.surface_noise_mm); the tables name the axis by `key`.
  std::vector<std::string> also;

  template <class V>
  void VisitFields(V& v) {
    v("key", key, "the swept config key: a key path or perturb.<type>.<option>");
    v("values", values, "the values it takes, in table-column order");
    v("also", also,
      "more keys that take the same value as key in each condition (e.g. the training noise "
      "with the test noise); the tables name the axis by key");
  }
  void Check() const;
};

// Bounds on what one run may ask for, checked before any work so a typo (a camera of 16384^2,
// a sweep of a million values) is a one-line error instead of hours or an exhausted machine.
// Raise one (--set limits.max_trials=...) to run a bigger plan on purpose.
struct LimitsOptions {
  int64_t max_trials = 10000000;
  int64_t max_conditions = 100000;
  int64_t max_camera_pixels = 4096 * 4096;

  template <class V>
  void VisitFields(V& v) {
    v("max_trials", max_trials,
      "largest plan: test cases x rows (the run is refused with its size above this)");
    v("max_conditions", max_conditions, "largest sweep grid: the product of its axes' values");
    v("max_camera_pixels", max_camera_pixels,
      "largest camera.width x camera.height (each worker holds ~40 bytes per pixel)");
  }
  void Check() const;
};

// An experiment config (JSON or YAML). Paths are relative to the config file.
struct ExperimentOptions {
  std::string name;
  uint64_t seed = 1;
  std::string dataset;
  std::vector<std::string> objects;  // empty: every object of the dataset
  Intrinsics camera;
  RenderOptions render;
  Lighting lighting;
  ViewSetOptions train;
  ViewSetOptions test = DefaultTestViews();
  SceneSourceOptions scenes;  // real captures instead of rendered test views
  TestSceneOptions test_scene;
  // An ordered list of {"type": ..., options} applied to test views (src/perturb/); parsed
  // into a chain by LoadExperiment so a bad entry fails before any work.
  nlohmann::json perturb = nlohmann::json::array();
  PreprocessOptions preprocess;
  // An ordered list of {"type": "esf", options...} (src/descriptors/), each optionally with a
  // "label" naming its table row (default: the type) and a "matcher" block merged over the
  // global one; created by LoadExperiment.
  nlohmann::json descriptors = nlohmann::json::array();
  MatcherOptions matcher;
  PoseOptions pose;
  VerifyOptions verify;
  LocalisationOptions localisation;
  MetricsOptions metrics;
  std::vector<SweepAxis> sweep;
  OutputOptions output;
  ReportOptions report;
  LimitsOptions limits;

  template <class V>
  void VisitFields(V& v) {
    v("name", name, "experiment name: names the results folder and the tables");
    v("seed", seed, "experiment seed: every random draw derives from it");
    v("dataset", dataset, "dataset manifest (datasets/*.json|yaml), relative to this config");
    v("objects", objects, "object ids to use (empty: all objects of the dataset)");
    v("camera", camera, "pinhole intrinsics (default Kinect v1, 640x480, f = 525)");
    v("render", render, "renderer settings");
    v("lighting", lighting, "scene lighting for every rendered view");
    v("train", train, "training views per object (default: the VCSH grid, 1,260 views)");
    v("test", test, "test views per object (default: 100 random off-grid views)");
    v("scenes", scenes,
      "real captures as the test input instead of rendered views: organized PCDs or depth+RGB "
      "PNGs, each segmented into clusters that every pipeline describes, matches and poses");
    v("test_scene", test_scene,
      "other catalog objects beside and behind the target in every rendered test view "
      "(default: none, the target alone); before the perturbations");
    v("perturb", perturb,
      "perturbations of the test views, in order: [{\"type\": \"depth_noise\", \"sigma_mm\": 2}, "
      "...] "
      "(types and options: the perturb.* keys below)");
    v("preprocess", preprocess, "from a view to the object's points with normals");
    v("descriptors", descriptors,
      "descriptor pipelines to compare, in row order: [{\"type\": \"esf\"}, {\"type\": "
      "\"grsd\", \"label\": \"grsd-2cm\", \"radius\": 0.02}, ...]; an entry's \"matcher\" "
      "block overrides the global matcher for that row (types and options: descriptors.* "
      "below)");
    v("matcher", matcher,
      "nearest-neighbour search or classifier over the training database (per row: a "
      "descriptor entry's \"matcher\")");
    v("pose", pose, "pose estimation from the matched training view");
    v("verify", verify, "pose verification by inlier fraction");
    v("localisation", localisation,
      "image search for the test object (cch, xy_histogram rows; the CCH paper's Table I)");
    v("metrics", metrics, "success thresholds and statistics");
    v("sweep", sweep,
      "conditions: [{\"key\": \"perturb.depth_noise.sigma_mm\", \"values\": [0, 2, 4]}, "
      "...]; several axes form a grid");
    v("output", output, "output settings");
    v("report", report, "confidence intervals and paired significance tests in the summary");
    v("limits", limits, "bounds on the run's size, checked before any work");
  }
  void Check() const;

  static ViewSetOptions DefaultTestViews();
};

// A row of the experiment (a pipeline), created from its descriptors[] entry.
// An entry's optional "matcher" block is merged over the experiment's: its keys replace the
// global ones (nested blocks key by key), so one config can compare classifiers per row.
// An entry whose type names a pipeline without a descriptor ({"type": "scaling_series", ...})
// leaves `descriptor` null (no training database, no matcher).
struct DescriptorEntry {
  std::string label;     // table row name: the entry's "label", else its type
  std::string pipeline;  // the registered pipeline that runs the row (runner/pipeline.h)
  std::shared_ptr<const Descriptor> descriptor;
  nlohmann::json options;  // resolved, for the training-cache key (without label and matcher)
  MatcherOptions matcher;  // the experiment's matcher with the entry's override applied
  // The experiment's pose with the entry's "pose" override applied (one row with the paper's
  // pose steps beside one with more); model_points and the distance-field cell stay the
  // experiment's, the models are shared by every row.
  PoseOptions pose;
};

// A loaded experiment: its options with paths resolved, and the document it came from.
struct Experiment {
  ExperimentOptions options;
  Document document;
  std::string config_path;
  std::string dataset_path;  // resolved against the config's folder
  std::string hash;          // of the resolved options: names the run in manifest.json
  std::shared_ptr<const PerturbationChain> perturb;  // from options.perturb, never null
  std::vector<DescriptorEntry> descriptors;          // from options.descriptors
};

// Loads a config, applies --set overrides, reads and checks the options. Throws InputError.
Experiment LoadExperiment(const std::string& config_path,
                          const std::vector<std::string>& overrides);

// The experiment a finished run's manifest.json records (`source` names it in errors): its
// resolved config read again, the dataset where the run found it. Throws InputError when the
// manifest lacks them or its config no longer gives the run's hash (another evalrun version).
Experiment ExperimentFromManifest(const nlohmann::json& manifest, const std::string& source);

// The experiment of one condition: `experiment` with each sweep axis set to its value
// (`values[i]` for sweep axis i). Throws InputError naming the sweep key when a value does not
// fit the option it sets.
Experiment ApplyCondition(const Experiment& experiment, const std::vector<nlohmann::json>& values);

// The wall-clock caps the config sets ("descriptors[1].pose.refine.max_time_ms = 200", a swept
// one as "sweep[0]: ..."), none by default. With one, results depend on the machine's speed and
// load: manifest.json lists them and the run warns.
std::vector<std::string> WallClockCaps(const Experiment& experiment);

// "key=value, key=value" ("all" without a sweep), for messages.
std::string ConditionLabel(const std::vector<SweepAxis>& sweep,
                           const std::vector<nlohmann::json>& values);

// Every condition of the sweep grid, last axis fastest; one empty condition without a sweep.
std::vector<std::vector<nlohmann::json>> SweepConditions(const std::vector<SweepAxis>& sweep);

}  // namespace evalrun
