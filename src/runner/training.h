#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "match/database.h"
#include "pose/estimate.h"
#include "runner/experiment.h"
#include "runner/results.h"

namespace evalrun {

// One descriptor trained on every training view of every catalog object: its database and,
// per view, what pose estimation needs of it. Read-only once built.
struct TrainedDescriptor {
  std::string key;  // the cache key: a hash of everything that produced it
  // What describes training and test views: the configured descriptor, or what Fit learned
  // from the training views (Descriptor::learns_from_training).
  std::shared_ptr<const Descriptor> descriptor;
  bool fitted = false;  // descriptor is what Fit learned (its options go into the cache)
  std::shared_ptr<const Database> database;
  // [object][view] in catalog and training-view order; views the descriptor could not
  // describe keep a default TrainingView and have no database entries.
  std::vector<std::vector<TrainingView>> views;
  TrainInfo info;
};

// The cache key of `descriptor` trained under `experiment` on `catalog`: evalrun's version
// and training format, each object's id and file contents (content_hash), camera, render
// settings, lighting, training views (and the seed when they are random), preprocessing, and
// the descriptor's type and resolved options.
std::string TrainingKey(const Experiment& experiment, const Catalog& catalog,
                        const DescriptorEntry& descriptor);

struct TrainSettings {
  int threads = 0;           // 0: all cores
  std::string cache_folder;  // empty: no cache
  bool progress = true;
};

// Trains `descriptors` (all with the same experiment's training settings): loads each from
// the cache when its file is there and intact, renders and describes the training views once
// for all the others, and stores them in the cache (atomically). A corrupt cache file is
// reported and rebuilt. Deterministic for any thread count. `keys[d]`, when given, is
// descriptors[d]'s TrainingKey, already computed by the caller.
std::vector<TrainedDescriptor> TrainDescriptors(
    const Experiment& experiment, const Catalog& catalog,
    const std::vector<const DescriptorEntry*>& descriptors, const TrainSettings& settings,
    const std::vector<std::string>& keys = {});

}  // namespace evalrun
