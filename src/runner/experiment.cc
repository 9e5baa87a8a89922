#include "runner/experiment.h"

#include <algorithm>
#include <cmath>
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
  for (size_t i = 0; i < also.size(); ++i) {
    if (also[i].empty())
      throw OptionError("also[" + std::to_string(i) + "]", "expected a key, found \"\"");
    if (also[i] == key || std::find(also.begin(), also.begin() + i, also[i]) != also.begin() + i)
      throw OptionError("also[" + std::to_string(i) + "]",
                        "expected a key other than key and the others, found \"" + also[i] + "\"");
  }
}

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
    for (const auto& [key, where] : keys)
      if (std::find(swept.begin(), swept.end(), key) != swept.end())
        throw OptionError(where, "expected each key once, found \"" + key + "\" twice");
    for (const auto& named : keys) swept.push_back(named.first);
  }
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
  experiment->hash = Hasher().Add(WriteOptions(experiment->options).dump()).HexDigest();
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

Experiment ApplyCondition(const Experiment& experiment, const std::vector<nlohmann::json>& values) {
  const std::vector<SweepAxis>& sweep = experiment.options.sweep;
  EVALRUN_CHECK(values.size() == sweep.size(), "one value per sweep axis");
  if (sweep.empty()) return experiment;
  Experiment condition;
  condition.config_path = experiment.config_path;
  condition.document = experiment.document;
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
