#include "runner/experiment.h"

#include <cmath>

#include "config/fields.h"
#include "util/files.h"
#include "util/hash.h"

namespace evalrun {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

void CheckInterval(const char* key, const std::vector<double>& range, double min, double max) {
  if (range.size() != 2)
    throw OptionError(key, "expected [min, max], found a list of " + std::to_string(range.size()));
  CheckRange(key, range[0], min, max);
  CheckRange(key, range[1], min, max);
  if (range[0] > range[1])
    throw OptionError(key, "expected min <= max, found [" + std::to_string(range[0]) + ", " +
                               std::to_string(range[1]) + "]");
}

}  // namespace

void ViewSetOptions::Check() const {
  CheckRange("first_elevation_deg", first_elevation_deg, -90, 90);
  CheckRange("elevation_step_deg", elevation_step_deg, 0, 180);
  CheckRange("elevation_count", elevation_count, 1, 1000);
  CheckRange("azimuth_step_deg", azimuth_step_deg, 0.01, 360);
  if (first_elevation_deg + (elevation_count - 1) * elevation_step_deg > 90)
    throw OptionError(
        "elevation_count",
        "expected the top ring at <= 90 deg, found " +
            std::to_string(first_elevation_deg + (elevation_count - 1) * elevation_step_deg));
  CheckPositive("distance", distance);
  CheckRange("count", count, 1, 10000000);
  CheckRange("min_elevation_deg", min_elevation_deg, -90, 90);
  CheckInterval("azimuth_deg", azimuth_deg, -720, 720);
  CheckInterval("elevation_deg", elevation_deg, -90, 90);
  CheckInterval("roll_deg", roll_deg, -360, 360);
  CheckInterval("distance_range", distance_range, 1e-3, 1e3);
}

std::vector<ViewPoint> ViewSetOptions::Generate(Rng& rng) const {
  switch (sampler) {
    case Sampler::kGrid: {
      GridViewOptions grid;
      grid.first_elevation_deg = first_elevation_deg;
      grid.elevation_step_deg = elevation_step_deg;
      grid.elevation_count = elevation_count;
      grid.azimuth_step_deg = azimuth_step_deg;
      grid.distance = distance;
      return GridViews(grid);
    }
    case Sampler::kFibonacci:
      return FibonacciViews(count, distance, min_elevation_deg * kDegToRad);
    case Sampler::kRandom: {
      RandomViewRanges ranges;
      ranges.azimuth_min = azimuth_deg[0] * kDegToRad;
      ranges.azimuth_max = azimuth_deg[1] * kDegToRad;
      ranges.elevation_min = elevation_deg[0] * kDegToRad;
      ranges.elevation_max = elevation_deg[1] * kDegToRad;
      ranges.roll_min = roll_deg[0] * kDegToRad;
      ranges.roll_max = roll_deg[1] * kDegToRad;
      ranges.distance_min = distance_range[0];
      ranges.distance_max = distance_range[1];
      return RandomViews(count, ranges, rng);
    }
  }
  return {};
}

ViewSetOptions ExperimentOptions::DefaultTestViews() {
  ViewSetOptions test;
  test.sampler = ViewSetOptions::Sampler::kRandom;
  test.count = 100;
  test.elevation_deg = {10, 70};
  test.roll_deg = {-15, 15};
  test.distance_range = {0.6, 1.0};
  return test;
}

void ExperimentOptions::Check() const {
  CheckNotEmpty("name", name);
  if (name.find_first_of("/\\ ") != std::string::npos)
    throw OptionError("name",
                      "expected a name without '/', '\\' or spaces, found \"" + name + "\"");
  CheckNotEmpty("dataset", dataset);
}

Experiment LoadExperiment(const std::string& config_path,
                          const std::vector<std::string>& overrides) {
  Experiment experiment;
  experiment.config_path = config_path;
  experiment.document = LoadDocument(config_path);
  for (const std::string& assignment : overrides) ApplyOverride(assignment, &experiment.document);
  experiment.options = ReadOptions<ExperimentOptions>(experiment.document);
  experiment.perturb = std::make_shared<const PerturbationChain>(
      CreatePerturbationChain(experiment.document, experiment.options.perturb, "perturb"));
  // The dataset path is relative to the file that named it (a base config or the CLI's cwd).
  const std::string& origin = experiment.document.OriginOf("dataset");
  const std::string base = origin == "--set" ? "" : ParentFolder(origin);
  experiment.dataset_path = ResolvePath(base, experiment.options.dataset);
  // The resolved chain (defaults filled in) replaces the raw list, for manifest.json and hash.
  experiment.options.perturb = experiment.perturb->ToJson();
  experiment.hash = Hasher().Add(WriteOptions(experiment.options).dump()).HexDigest();
  return experiment;
}

}  // namespace evalrun
