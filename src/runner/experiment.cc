#include "runner/experiment.h"

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config/fields.h"
#include "geometry/angles.h"
#include "runner/pipeline.h"
#include "util/error.h"
#include "util/files.h"
#include "util/hash.h"

namespace evalrun {
namespace {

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
  CheckRange("surface_points", surface_points, 1, 100000000);
  CheckRange("surface_noise_mm", surface_noise_mm, 0, 1000);
}

int64_t ViewSetOptions::MaxCount() const {
  if (sampler != Sampler::kGrid) return count;
  return int64_t{elevation_count} * std::lround(360.0 / azimuth_step_deg);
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
      return FibonacciViews(count, distance, DegToRad(min_elevation_deg));
    case Sampler::kRandom: {
      RandomViewRanges ranges;
      ranges.azimuth_min = DegToRad(azimuth_deg[0]);
      ranges.azimuth_max = DegToRad(azimuth_deg[1]);
      ranges.elevation_min = DegToRad(elevation_deg[0]);
      ranges.elevation_max = DegToRad(elevation_deg[1]);
      ranges.roll_min = DegToRad(roll_deg[0]);
      ranges.roll_max = DegToRad(roll_deg[1]);
      ranges.distance_min = distance_range[0];
      ranges.distance_max = distance_range[1];
      return RandomViews(count, ranges, rng);
    }
    case Sampler::kSurface: {
      ViewPoint camera;
      camera.distance = distance;
      return std::vector<ViewPoint>(static_cast<size_t>(count), camera);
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

void SweepAxis::Check() const {
  CheckNotEmpty("key", key);
  if (values.empty()) throw OptionError("values", "expected at least one value, found none");
  // Two equal values would be two table columns but one summary row (JSON compares 1 and 1.0
  // as equal, as the summary does).
  std::set<nlohmann::json> seen;
  for (size_t i = 0; i < values.size(); ++i)
    if (!seen.insert(values[i]).second)
      throw OptionError("values[" + std::to_string(i) + "]",
                        "expected distinct values, found " + values[i].dump() + " twice");
  for (size_t i = 0; i < also.size(); ++i) {
    if (also[i].empty())
      throw OptionError("also[" + std::to_string(i) + "]", "expected a key, found \"\"");
    if (also[i] == key || std::find(also.begin(), also.begin() + i, also[i]) != also.begin() + i)
      throw OptionError("also[" + std::to_string(i) + "]",
                        "expected a key other than key and the others, found \"" + also[i] + "\"");
  }
}

void OutputOptions::Check() const { CheckRange("gallery", gallery, 0, 1000); }

void ReportOptions::Check() const {
  CheckRange("confidence", confidence, 0.5, 0.999);
  CheckRange("bootstrap", bootstrap, 0, 100000);
}

void LimitsOptions::Check() const {
  CheckRange("max_trials", static_cast<double>(max_trials), 1, 1e12);
  CheckRange("max_conditions", static_cast<double>(max_conditions), 1, 1e12);
  CheckRange("max_camera_pixels", static_cast<double>(max_camera_pixels), 1, 16384.0 * 16384);
}

namespace {

// Keys read once per run rather than per condition: sweeping one would change nothing, or
// only part of the run, under table columns that say otherwise.
struct FixedKey {
  const char* key;  // the key and everything below it
  const char* reason;
};
constexpr FixedKey kFixedKeys[] = {
    {"name", "it names the run"},
    {"dataset", "the catalog is loaded once"},
    {"objects", "the catalog is loaded once"},
    {"output", "one run writes one set of files"},
    {"sweep", "the conditions come from it"},
    {"seed", "perturbations and object models draw from the run's seed"},
    {"camera", "the test renderers are made once per worker"},
    {"render", "the test renderers are made once per worker"},
    {"limits", "they bound the whole run"},
    {"report", "the summary's statistics are computed once per run"},
    {"scenes.files", "the scene pictures and BOP files follow the run's scenes"},
    {"scenes.pictures", "the pictures are written once per run"},
    {"pose.model_points", "the object models are built once"},
    {"pose.scaling_series.field_cell_mm", "the distance fields are built once"},
    {"metrics.max_model_points", "the object models are built once"},
    {"metrics.top_k", "the summary counts top-k once per run"},
};

bool IsOrIsBelow(const std::string& key, const std::string& prefix) {
  return key.compare(0, prefix.size(), prefix) == 0 &&
         (key.size() == prefix.size() || key[prefix.size()] == '.' || key[prefix.size()] == '[');
}

// Why `key` cannot be a sweep axis, or "" when it can.
std::string WhyFixed(const std::string& key) {
  for (const FixedKey& fixed : kFixedKeys)
    if (IsOrIsBelow(key, fixed.key)) return fixed.reason;
  // A row's options may vary; the row itself (its type, label, presence) may not.
  static const std::regex kRow("descriptors(\\[[0-9]+\\](\\.(label|type))?)?");
  if (std::regex_match(key, kRow)) return "the table's rows are fixed per run";
  return "";
}

// The number of conditions of `sweep` (the product of its axes' sizes), saturating at `limit`+1.
int64_t ConditionCount(const std::vector<SweepAxis>& sweep, int64_t limit) {
  int64_t count = 1;
  for (const SweepAxis& axis : sweep) {
    count *= static_cast<int64_t>(axis.values.size());
    if (count > limit) return limit + 1;
  }
  return count;
}

}  // namespace

void ExperimentOptions::Check() const {
  CheckFileName("name", name);  // it names the results folder and the BOP files
  if (name.find(' ') != std::string::npos)
    throw OptionError("name",
                      "expected a name without '/', '\\' or spaces, found \"" + name + "\"");
  CheckNotEmpty("dataset", dataset);
  if (!scenes.files.empty() && perturb.is_array() && !perturb.empty())
    throw OptionError("perturb",
                      fmt::format("expected no perturbations with scenes.files (real captures are "
                                  "used as they are), found {}",
                                  perturb.size()));
  if (!descriptors.is_array())
    throw OptionError("descriptors", "expected a list of {\"type\": ...}, found " +
                                         std::string(descriptors.type_name()));
  // Every key (an axis's key and its `also` keys) is swept by one axis only (SweepAxis::Check
  // keeps an axis's own keys apart).
  std::vector<std::string> swept;  // the earlier axes' keys
  for (size_t i = 0; i < sweep.size(); ++i) {
    const std::string axis = "sweep[" + std::to_string(i) + "]";
    std::vector<std::pair<std::string, std::string>> keys = {{sweep[i].key, axis + ".key"}};
    for (size_t a = 0; a < sweep[i].also.size(); ++a)
      keys.emplace_back(sweep[i].also[a], axis + ".also[" + std::to_string(a) + "]");
    for (const auto& [key, where] : keys) {
      if (std::find(swept.begin(), swept.end(), key) != swept.end())
        throw OptionError(where, "expected each key once, found \"" + key + "\" twice");
      const std::string why = WhyFixed(key);
      if (!why.empty())
        throw OptionError(where, "expected a key that can vary per condition, found \"" + key +
                                     "\" (" + why + ")");
    }
    for (const auto& named : keys) swept.push_back(named.first);
  }
  if (ConditionCount(sweep, limits.max_conditions) > limits.max_conditions)
    throw OptionError("sweep", fmt::format("expected at most limits.max_conditions = {} "
                                           "conditions, found more (raise the limit to run them)",
                                           limits.max_conditions));
  const int64_t pixels = int64_t{camera.width} * camera.height;
  if (pixels > limits.max_camera_pixels)
    throw OptionError("camera",
                      fmt::format("expected at most limits.max_camera_pixels = {} "
                                  "pixels, found {} x {} = {}",
                                  limits.max_camera_pixels, camera.width, camera.height, pixels));
}

namespace {

// The descriptors[] types of pipelines without a descriptor.
std::vector<std::string> EntryPipelines() {
  std::vector<std::string> types;
  for (const PipelineRegistration& registration : Pipelines())
    if (!registration.entry_type.empty()) types.push_back(registration.entry_type);
  return types;
}

// Reads the options of a loaded (and possibly overridden) document into `experiment`.
void ReadExperiment(Experiment* experiment) {
  experiment->options = ReadOptions<ExperimentOptions>(experiment->document);
  experiment->perturb = std::make_shared<const PerturbationChain>(
      CreatePerturbationChain(experiment->document, experiment->options.perturb, "perturb"));
  experiment->descriptors.clear();
  std::set<std::string> labels;
  const nlohmann::json& entries = experiment->options.descriptors;
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string key = "descriptors[" + std::to_string(i) + "]";
    nlohmann::json spec = entries[i];
    DescriptorEntry entry;
    if (spec.is_object() && spec.contains("label")) {
      if (!spec["label"].is_string())
        throw InputError(experiment->document.OriginOf(key + ".label") + ": " + key +
                         ".label: expected a string, found " + spec["label"].dump());
      entry.label = spec["label"].get<std::string>();
      try {
        CheckFileName("label", entry.label);  // it names the row's BOP results file
      } catch (const OptionError& e) {
        throw InputError(experiment->document.OriginOf(key + ".label") + ": " + key +
                         ".label: " + e.what());
      }
      spec.erase("label");
    }
    // Read over a copy of the global matcher: the reader keeps what the block does not name,
    // nested blocks too, so this is a key-by-key merge with the usual errors and checks.
    entry.matcher = experiment->options.matcher;
    if (spec.is_object() && spec.contains("matcher")) {
      ReadOptions(experiment->document, spec["matcher"], key + ".matcher", &entry.matcher);
      spec.erase("matcher");
    }
    entry.pose = experiment->options.pose;
    if (spec.is_object() && spec.contains("pose")) {
      ReadOptions(experiment->document, spec["pose"], key + ".pose", &entry.pose);
      spec.erase("pose");
      const PoseOptions& shared = experiment->options.pose;
      if (entry.pose.model_points != shared.model_points)
        throw InputError(fmt::format(
            "{}: {}.pose.model_points: expected the experiment's pose.model_points ({}: the "
            "models are shared by every row), found {}",
            experiment->document.OriginOf(key + ".pose.model_points"), key, shared.model_points,
            entry.pose.model_points));
      if (entry.pose.scaling_series.field_cell_mm != shared.scaling_series.field_cell_mm)
        throw InputError(fmt::format(
            "{}: {}.pose.scaling_series.field_cell_mm: expected the experiment's ({} mm: the "
            "distance fields are built once per run), found {}",
            experiment->document.OriginOf(key + ".pose.scaling_series.field_cell_mm"), key,
            shared.scaling_series.field_cell_mm, entry.pose.scaling_series.field_cell_mm));
    }
    const std::string type = spec.is_object() && spec.contains("type") && spec["type"].is_string()
                                 ? spec["type"].get<std::string>()
                                 : std::string();
    if (const PipelineRegistration* pipeline = FindPipelineByEntryType(type)) {
      entry.pipeline = pipeline->name;
      entry.options = pipeline->read_options(experiment->document, spec, key);
      if (entry.label.empty()) entry.label = type;
    } else {
      // The descriptor registry knows descriptors only; an unknown type hears of the pipelines
      // without a descriptor too.
      const std::vector<std::string> names = DescriptorNames();
      if (!type.empty() && std::find(names.begin(), names.end(), type) == names.end())
        throw InputError(
            fmt::format("{}: {}.type: expected one of {}, or the pipeline{} {}, found {}",
                        experiment->document.OriginOf(key + ".type"), key, fmt::join(names, ", "),
                        EntryPipelines().size() > 1 ? "s" : "", fmt::join(EntryPipelines(), ", "),
                        spec["type"].dump()));
      entry.descriptor = CreateDescriptor(spec, key, experiment->document);
      entry.pipeline = SelectPipeline(*entry.descriptor);
      if (entry.label.empty()) entry.label = std::string(entry.descriptor->name());
      entry.options = entry.descriptor->options();
    }
    if (!labels.insert(entry.label).second)
      throw InputError(experiment->document.OriginOf(key) + ": " + key +
                       ": expected a unique row name, found \"" + entry.label +
                       "\" twice (give one a \"label\")");
    experiment->descriptors.push_back(std::move(entry));
  }
  // Pipelines that learn from training images and read test images (the scaling_series
  // pipeline's colour models and segmentation): whole-object observations have neither.
  for (const DescriptorEntry& entry : experiment->descriptors) {
    if (!FindPipeline(entry.pipeline)->needs_images) continue;
    for (const char* set : {"train", "test"}) {
      const ViewSetOptions& views =
          std::string(set) == "train" ? experiment->options.train : experiment->options.test;
      if (views.sampler == ViewSetOptions::Sampler::kSurface)
        throw InputError(fmt::format(
            "{}: {}.sampler: expected rendered views (grid, fibonacci or random) for the "
            "{} pipeline (it learns from and reads images), found \"surface\"",
            experiment->document.OriginOf(std::string(set) + ".sampler"), set, entry.pipeline));
    }
  }
  // The dataset path is relative to the file that named it (a base config or the CLI's cwd).
  const std::string& origin = experiment->document.OriginOf("dataset");
  const std::string base = origin == "--set" ? "" : ParentFolder(origin);
  experiment->dataset_path = ResolvePath(base, experiment->options.dataset);
  // Whole-object observations are not rendered: a perturbation of the image would be ignored
  // silently (their noise is test.surface_noise_mm).
  if (experiment->options.test.sampler == ViewSetOptions::Sampler::kSurface &&
      !experiment->perturb->empty())
    throw InputError(experiment->document.OriginOf("perturb") +
                     ": perturb: expected no perturbations with test.sampler \"surface\" "
                     "(whole-object observations are not rendered; use "
                     "test.surface_noise_mm), found " +
                     std::to_string(experiment->perturb->size()));
  if (experiment->options.test.sampler == ViewSetOptions::Sampler::kSurface &&
      experiment->options.test_scene.distractors > 0)
    throw InputError(experiment->document.OriginOf("test_scene.distractors") +
                     ": test_scene.distractors: expected 0 with test.sampler \"surface\" "
                     "(whole-object observations are not rendered), found " +
                     std::to_string(experiment->options.test_scene.distractors));
  // The resolved chain (defaults filled in) replaces the raw list, for manifest.json and hash.
  experiment->options.perturb = experiment->perturb->ToJson();
  // Limits bound the run without changing its results: a run resumed with a raised limit is
  // the same run.
  nlohmann::json hashed = WriteOptions(experiment->options);
  hashed.erase("limits");
  experiment->hash = Hasher().Add(hashed.dump()).HexDigest();
}

}  // namespace

Experiment LoadExperiment(const std::string& config_path,
                          const std::vector<std::string>& overrides) {
  Experiment experiment;
  experiment.config_path = config_path;
  experiment.document = LoadDocument(config_path);
  for (const std::string& assignment : overrides) ApplyOverride(assignment, &experiment.document);
  ReadExperiment(&experiment);
  // Every condition must be valid before any work: materialise each once.
  for (const auto& values : SweepConditions(experiment.options.sweep))
    ApplyCondition(experiment, values);
  return experiment;
}

Experiment ExperimentFromManifest(const nlohmann::json& manifest, const std::string& source) {
  for (const char* key : {"config", "config_path", "dataset_path", "config_hash"})
    if (!manifest.contains(key))
      throw InputError(fmt::format(
          "{}: {}: expected the key of a finished run's manifest, found none", source, key));
  Experiment experiment;
  try {
    experiment.config_path = manifest.at("config_path").get<std::string>();
    experiment.document.root = manifest.at("config");
    experiment.document.path = experiment.config_path;
    ReadExperiment(&experiment);
    experiment.dataset_path = manifest.at("dataset_path").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(
        fmt::format("{}: expected a manifest.json written by evalrun ({})", source, e.what()));
  }
  if (experiment.hash != manifest.at("config_hash"))
    throw InputError(fmt::format(
        "{}: config_hash: expected {} (this evalrun's reading of the recorded config), found {}: "
        "the run was made by another version of evalrun",
        source, experiment.hash, manifest.at("config_hash").dump()));
  return experiment;
}

namespace {

// A copy of `document` without its sweep, for one condition: the sweep's values would make
// each condition's copy, reading and hash as long as the sweep, the set-up quadratic.
Document WithoutSweep(const Document& document) {
  Document copy;
  copy.path = document.path;
  copy.root = nlohmann::json::object();
  for (auto it = document.root.begin(); it != document.root.end(); ++it)
    if (it.key() != "sweep") copy.root[it.key()] = it.value();
  // Origins are sorted: "sweep", "sweep.…", "sweep[…" sit between "sweep" and "sweep\\".
  const auto first = document.origins.lower_bound("sweep");
  const auto last = document.origins.lower_bound("sweep\\");
  copy.origins.insert(document.origins.begin(), first);
  copy.origins.insert(last, document.origins.end());
  copy.origins["sweep"] = document.OriginOf("sweep");  // names the sweep in errors
  return copy;
}

}  // namespace

Experiment ApplyCondition(const Experiment& experiment, const std::vector<nlohmann::json>& values) {
  const std::vector<SweepAxis>& sweep = experiment.options.sweep;
  EVALRUN_CHECK(values.size() == sweep.size(), "one value per sweep axis");
  if (sweep.empty()) return experiment;
  Experiment condition;
  condition.config_path = experiment.config_path;
  condition.document = WithoutSweep(experiment.document);
  for (size_t i = 0; i < sweep.size(); ++i) {
    std::vector<std::string> keys = {sweep[i].key};
    keys.insert(keys.end(), sweep[i].also.begin(), sweep[i].also.end());
    for (const std::string& key : keys) {
      const std::string where = experiment.document.OriginOf("sweep") + ": sweep[" +
                                std::to_string(i) + "] (" + key + " = " + values[i].dump() + ")";
      try {
        if (key.rfind("perturb.", 0) == 0) {
          nlohmann::json& chain = condition.document.root["perturb"];
          if (chain.is_null()) chain = nlohmann::json::array();
          const std::string type_dot_param = key.substr(8);
          SetChainParameter(&chain, type_dot_param, values[i]);
          // Errors name the chain's key path ("perturb[1].sigma_mm"): point that one at the sweep.
          const std::string type = type_dot_param.substr(0, type_dot_param.find('.'));
          const std::string param = type_dot_param.substr(type.size() + 1);
          for (size_t e = 0; e < chain.size(); ++e) {
            if (chain[e].is_object() && chain[e].value("type", "") == type)
              condition.document.origins["perturb[" + std::to_string(e) + "]." + param] = where;
          }
        } else {
          ApplyOverride(key + "=" + values[i].dump(), &condition.document);
          condition.document.origins[key] = where;
        }
      } catch (const InputError& e) {
        throw InputError(where + ": " + e.what());
      }
    }
  }
  try {
    ReadExperiment(&condition);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (in the sweep condition " +
                     ConditionLabel(sweep, values) + ")");
  }
  return condition;
}

std::vector<std::string> WallClockCaps(const Experiment& experiment) {
  std::vector<std::string> caps;
  const std::vector<DescriptorEntry>& entries = experiment.descriptors;
  for (size_t d = 0; d < entries.size(); ++d) {
    if (entries[d].pose.refine.max_time_ms > 0)
      caps.push_back(fmt::format("descriptors[{}].pose.refine.max_time_ms = {} ({})", d,
                                 entries[d].pose.refine.max_time_ms, entries[d].label));
  }
  const std::vector<SweepAxis>& sweep = experiment.options.sweep;
  for (size_t i = 0; i < sweep.size(); ++i) {
    std::vector<std::string> keys = {sweep[i].key};
    keys.insert(keys.end(), sweep[i].also.begin(), sweep[i].also.end());
    for (const std::string& key : keys) {
      const bool timed = key.size() >= 11 && key.compare(key.size() - 11, 11, "max_time_ms") == 0;
      const bool set = std::any_of(sweep[i].values.begin(), sweep[i].values.end(),
                                   [](const nlohmann::json& v) { return v != 0; });
      if (timed && set) caps.push_back(fmt::format("sweep[{}]: {}", i, key));
    }
  }
  return caps;
}

std::string ConditionLabel(const std::vector<SweepAxis>& sweep,
                           const std::vector<nlohmann::json>& values) {
  if (sweep.empty()) return "all";
  std::string label;
  for (size_t i = 0; i < sweep.size(); ++i)
    label += (i ? ", " : "") + sweep[i].key + "=" + values[i].dump();
  return label;
}

std::vector<std::vector<nlohmann::json>> SweepConditions(const std::vector<SweepAxis>& sweep) {
  std::vector<std::vector<nlohmann::json>> conditions{{}};
  for (const SweepAxis& axis : sweep) {
    std::vector<std::vector<nlohmann::json>> next;
    for (const auto& prefix : conditions) {
      for (const nlohmann::json& value : axis.values) {
        next.push_back(prefix);
        next.back().push_back(value);
      }
    }
    conditions = std::move(next);
  }
  return conditions;
}

}  // namespace evalrun
