#pragma once

// What the pipelines of a run learn, trained once per distinct key and shared: training
// databases (all databases a condition needs are trained in one pass over the training views,
// and cached on disk), and anything else a pipeline builds from them (matchers, classifiers,
// colour models), kept for the run. A sweep over test conditions trains once.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset/catalog.h"
#include "runner/experiment.h"
#include "runner/training.h"

namespace evalrun {

// What identifies a trained thing: its kind ("database", "matcher", "classifier",
// "colour_models", ...) and everything it depends on. Equal keys, equal things.
struct CacheKey {
  std::string kind;
  nlohmann::json inputs;

  bool operator<(const CacheKey& other) const {
    return kind != other.kind ? kind < other.kind : inputs < other.inputs;
  }
};

class TrainingStore {
 public:
  TrainingStore(const Catalog& catalog, const TrainSettings& settings)
      : catalog_(catalog), settings_(settings) {}

  // The database of `entry` under `condition`: Request it before TrainRequested, Database after
  // (the entry, of the condition's Experiment, stands for both).
  void Request(const Experiment& condition, const DescriptorEntry& entry);
  // Trains (or loads from the disk cache) every requested database not in the store, in one
  // pass over `condition`'s training views.
  void TrainRequested(const Experiment& condition);
  std::shared_ptr<const TrainedDescriptor> Database(const DescriptorEntry& entry) const;

  // The thing of `key`, built by `build` the first time it is asked for.
  template <class T>
  std::shared_ptr<const T> Shared(const CacheKey& key,
                                  const std::function<std::shared_ptr<const T>()>& build) {
    auto [it, inserted] = shared_.try_emplace(key);
    if (inserted) it->second = build();
    return std::static_pointer_cast<const T>(it->second);
  }

  const Catalog& catalog() const { return catalog_; }
  const TrainSettings& settings() const { return settings_; }

 private:
  const Catalog& catalog_;
  TrainSettings settings_;
  std::map<std::string, std::shared_ptr<const TrainedDescriptor>> databases_;  // by TrainingKey
  std::vector<std::pair<const DescriptorEntry*, std::string>> requested_;      // with its key
  // Each requested entry's TrainingKey, computed once (entries outlive the store's use).
  std::map<const DescriptorEntry*, std::string> keys_;
  std::map<CacheKey, std::shared_ptr<const void>> shared_;
};

}  // namespace evalrun
