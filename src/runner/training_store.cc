#include "runner/training_store.h"

#include <algorithm>

#include "util/error.h"

namespace evalrun {

void TrainingStore::Request(const Experiment& condition, const DescriptorEntry& entry) {
  std::string key = TrainingKey(condition, catalog_, entry);
  const bool known = databases_.count(key) > 0 ||
                     std::any_of(requested_.begin(), requested_.end(),
                                 [&](const auto& request) { return request.second == key; });
  if (!known) requested_.emplace_back(&entry, std::move(key));
}

void TrainingStore::TrainRequested(const Experiment& condition) {
  if (requested_.empty()) return;
  std::vector<const DescriptorEntry*> entries;
  for (const auto& request : requested_) entries.push_back(request.first);
  std::vector<TrainedDescriptor> trained =
      TrainDescriptors(condition, catalog_, entries, settings_);
  for (size_t i = 0; i < trained.size(); ++i)
    databases_[requested_[i].second] =
        std::make_shared<const TrainedDescriptor>(std::move(trained[i]));
  requested_.clear();
}

std::shared_ptr<const TrainedDescriptor> TrainingStore::Database(
    const Experiment& condition, const DescriptorEntry& entry) const {
  const auto it = databases_.find(TrainingKey(condition, catalog_, entry));
  EVALRUN_CHECK(it != databases_.end(), "a database asked for before it was requested and trained");
  return it->second;
}

}  // namespace evalrun
