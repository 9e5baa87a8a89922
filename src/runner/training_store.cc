#include "runner/training_store.h"

#include <algorithm>

#include "util/error.h"

namespace evalrun {

void TrainingStore::Request(const Experiment& condition, const DescriptorEntry& entry) {
  const std::string& key =
      keys_.try_emplace(&entry, TrainingKey(condition, catalog_, entry)).first->second;
  const bool known = databases_.count(key) > 0 ||
                     std::any_of(requested_.begin(), requested_.end(),
                                 [&](const auto& request) { return request.second == key; });
  if (!known) requested_.emplace_back(&entry, key);
}

void TrainingStore::TrainRequested(const Experiment& condition) {
  if (requested_.empty()) return;
  std::vector<const DescriptorEntry*> entries;
  std::vector<std::string> keys;
  for (const auto& [entry, key] : requested_) {
    entries.push_back(entry);
    keys.push_back(key);
  }
  std::vector<TrainedDescriptor> trained =
      TrainDescriptors(condition, catalog_, entries, settings_, keys);
  for (size_t i = 0; i < trained.size(); ++i)
    databases_[requested_[i].second] =
        std::make_shared<const TrainedDescriptor>(std::move(trained[i]));
  requested_.clear();
}

std::shared_ptr<const TrainedDescriptor> TrainingStore::Database(
    const DescriptorEntry& entry) const {
  const auto key = keys_.find(&entry);
  const auto it = key == keys_.end() ? databases_.end() : databases_.find(key->second);
  EVALRUN_CHECK(it != databases_.end(), "a database asked for before it was requested and trained");
  return it->second;
}

}  // namespace evalrun
