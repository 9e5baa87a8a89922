#include "match/matcher.h"

#include <cmath>
#include <limits>

#include "match/brute_force.h"
#include "match/kdtree.h"
#include "util/error.h"

namespace evalrun {

namespace {

struct NamedMatcher {
  const char* name;
  MatcherType type;
};

// Sorted by name.
constexpr NamedMatcher kMatchers[] = {
    {"brute_force", MatcherType::kBruteForce},
    {"kdtree", MatcherType::kKdTree},
};

bool Better(float distance, uint32_t entry, const Match& than) {
  return distance < than.distance || (distance == than.distance && entry < than.entry);
}

}  // namespace

TopK::TopK(size_t k, MatchGroup group, const Database& database)
    : k_(k), group_(group), database_(&database) {
  EVALRUN_CHECK(k >= 1, "top-k with k = 0");
  items_.reserve(k + 1);
  groups_.reserve(k + 1);
  if (group == MatchGroup::kObject)
    object_best_.assign(static_cast<size_t>(database.object_count()),
                        std::numeric_limits<float>::infinity());
}

float TopK::bound() const {
  return full() ? items_.back().distance : std::numeric_limits<float>::infinity();
}

int64_t TopK::GroupOf(uint32_t entry) const {
  return group_ == MatchGroup::kObject ? database_->label(entry).object : int64_t{entry};
}

void TopK::Offer(float distance, uint32_t entry, int32_t query_histogram) {
  if (std::isnan(distance)) return;
  const int64_t group = GroupOf(entry);
  for (size_t i = 0; i < items_.size(); ++i) {
    if (groups_[i] != group) continue;
    if (!Better(distance, entry, items_[i])) return;
    Remove(i);
    break;
  }
  if (full() && !Better(distance, entry, items_.back())) return;
  size_t position = items_.size();
  while (position > 0 && Better(distance, entry, items_[position - 1])) --position;
  items_.insert(items_.begin() + static_cast<std::ptrdiff_t>(position),
                Match{entry, distance, query_histogram});
  groups_.insert(groups_.begin() + static_cast<std::ptrdiff_t>(position), group);
  if (!object_best_.empty()) object_best_[static_cast<size_t>(group)] = distance;
  if (items_.size() > k_) Remove(k_);
}

void TopK::Remove(size_t index) {
  if (!object_best_.empty())
    object_best_[static_cast<size_t>(groups_[index])] = std::numeric_limits<float>::infinity();
  items_.erase(items_.begin() + static_cast<std::ptrdiff_t>(index));
  groups_.erase(groups_.begin() + static_cast<std::ptrdiff_t>(index));
}

Matcher::Matcher(std::shared_ptr<const Database> database, DistanceType distance)
    : database_(std::move(database)), distance_(distance) {
  EVALRUN_CHECK(database_ != nullptr, "matcher without a database");
}

std::vector<Match> Matcher::Search(const std::vector<std::vector<float>>& histograms, size_t k,
                                   MatchGroup group) const {
  return SearchBins(std::vector<Bins>(histograms.begin(), histograms.end()), k, group);
}

std::vector<Match> Matcher::Search(Bins histogram, size_t k, MatchGroup group) const {
  return SearchBins({histogram}, k, group);
}

std::vector<Match> Matcher::SearchBins(const std::vector<Bins>& histograms, size_t k,
                                       MatchGroup group) const {
  if (k == 0 || histograms.empty() || database_->empty()) return {};
  for (const Bins& histogram : histograms) {
    EVALRUN_CHECK(histogram.size == database_->dimension(),
                  "a query of " + std::to_string(histogram.size) + " bins for a database of " +
                      std::to_string(database_->dimension()));
    for (size_t i = 0; i < histogram.size; ++i)
      EVALRUN_CHECK(std::isfinite(histogram.data[i]), "non-finite query bin " + std::to_string(i));
  }
  TopK result(k, group, *database_);
  SearchInto(histograms, &result);
  return result.matches();
}

void MatcherOptions::Check() const {
  CheckRange("k", k, 1, 100000);
  if (!distance.empty()) {
    bool known = false;
    for (const auto& name : DistanceNames()) known = known || name == distance;
    if (!known)
      throw OptionError("distance", "expected one of " + DistanceNameList() +
                                        " (or empty for the descriptor's default), found \"" +
                                        distance + "\"");
    if (type == MatcherType::kKdTree && !KdTreeSupports(ParseDistance(distance)))
      throw OptionError("distance",
                        "expected a distance the kdtree matcher supports (chi2, "
                        "hellinger, l1, l2), found \"" +
                            distance + "\"");
  }
  CheckRange("trees", trees, 1, 64);
  CheckRange("checks", checks, 1, 1e9);
}

std::vector<std::string> MatcherTypeNames() {
  std::vector<std::string> names;
  for (const auto& entry : kMatchers) names.emplace_back(entry.name);
  return names;
}

MatcherType ParseMatcherType(std::string_view name) {
  std::string list;
  for (const auto& entry : kMatchers) {
    if (name == entry.name) return entry.type;
    list += (list.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw InputError("unknown matcher \"" + std::string(name) + "\": expected one of " + list);
}

std::unique_ptr<Matcher> CreateMatcher(const MatcherOptions& options,
                                       std::shared_ptr<const Database> database,
                                       DistanceType default_distance, uint64_t seed, int threads) {
  const std::string_view name =
      options.distance.empty() ? DistanceName(default_distance) : options.distance;
  const DistanceType distance = ParseDistance(name);
  if (options.type == MatcherType::kKdTree) {
    if (!KdTreeSupports(distance))
      throw InputError("matcher: the kdtree matcher supports chi2, hellinger, l1 and l2, not \"" +
                       std::string(name) + "\"" +
                       (options.distance.empty() ? " (the descriptor's default distance)" : ""));
    KdTreeOptions kdtree;
    kdtree.trees = options.trees;
    kdtree.checks = options.checks;
    kdtree.seed = seed;
    kdtree.threads = threads;
    return std::make_unique<KdTreeMatcher>(std::move(database), distance, kdtree);
  }
  BruteForceOptions brute_force;
  brute_force.early_abandoning = options.early_abandoning;
  return std::make_unique<BruteForceMatcher>(std::move(database), distance, brute_force);
}

}  // namespace evalrun
