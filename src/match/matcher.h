#pragma once

// Nearest-neighbour search over a training Database: the common interface, the result type and
// the config options. Implementations: BruteForceMatcher (exact, brute_force.h) and
// KdTreeMatcher (approximate randomised kd-trees, kdtree.h).
//
// Results are deterministic: sorted by (distance, entry index), so ties go to the lower
// database index; every implementation is seeded and its Search is const and safe to call
// from many threads at once on one matcher.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "config/fields.h"
#include "histogram/distance.h"
#include "match/classifier.h"
#include "match/database.h"

namespace evalrun {

// One match: a database entry and its distance to the query (lower is better).
struct Match {
  uint32_t entry = 0;           // database index; its label says object, view, histogram
  float distance = 0;           // the distance function's value (distance.h), not squared
  int32_t query_histogram = 0;  // which query histogram achieved it

  bool operator==(const Match& other) const {
    return entry == other.entry && distance == other.distance &&
           query_histogram == other.query_histogram;
  }
};

// What the k results are the k best of.
enum class MatchGroup {
  kEntry,   // k distinct database entries (views)
  kObject,  // the best entry of each of the k best objects (top-k recognition)
};

// The k best (distance, entry) offers, at most one per group (entry or object); a search's
// pruning bound is the k-th best distance. Used by every matcher; exposed for tests.
class TopK {
 public:
  TopK(size_t k, MatchGroup group, const Database& database);

  bool full() const { return items_.size() == k_; }
  // The k-th best distance, +infinity until k groups have been offered.
  float bound() const;
  // What `entry` must beat to change the result: bound(), or when its object is already in
  // the top k (kObject), that object's best distance (the views of the best objects are most
  // of what a top-k-objects search compares closely).
  float BoundFor(uint32_t entry) const {
    if (group_ != MatchGroup::kObject) return bound();
    const float best = object_best_[static_cast<size_t>(database_->label(entry).object)];
    return best < bound() ? best : bound();
  }
  // Keeps the offer if it beats the k-th best (or its group's current best): by distance,
  // then by the lower entry index. NaN distances are ignored.
  void Offer(float distance, uint32_t entry, int32_t query_histogram);
  // Sorted best first.
  const std::vector<Match>& matches() const { return items_; }

 private:
  int64_t GroupOf(uint32_t entry) const;
  void Remove(size_t index);

  size_t k_;
  MatchGroup group_;
  const Database* database_;
  std::vector<Match> items_;
  std::vector<int64_t> groups_;     // parallel to items_
  std::vector<float> object_best_;  // kObject: per object, its distance in items_ or +infinity
};

class Matcher {
 public:
  virtual ~Matcher() = default;

  virtual std::string_view name() const = 0;
  const Database& database() const { return *database_; }
  DistanceType distance() const { return distance_; }

  // The k best matches of a signature's histograms. An entry's distance is its smallest over
  // the query histograms (OUR-CVFH matches every SGURF histogram against the database and
  // keeps the best). Fewer than k when the database has fewer entries (or objects).
  // Histograms must have database().dimension() finite bins (std::logic_error otherwise).
  std::vector<Match> Search(const std::vector<std::vector<float>>& histograms, size_t k,
                            MatchGroup group = MatchGroup::kEntry) const;
  std::vector<Match> Search(Bins histogram, size_t k, MatchGroup group = MatchGroup::kEntry) const;

 protected:
  Matcher(std::shared_ptr<const Database> database, DistanceType distance);
  virtual void SearchInto(const std::vector<Bins>& histograms, TopK* result) const = 0;

 private:
  std::vector<Match> SearchBins(const std::vector<Bins>& histograms, size_t k,
                                MatchGroup group) const;

  std::shared_ptr<const Database> database_;
  DistanceType distance_;
};

enum class MatcherType { kBruteForce, kKdTree };

// What ranks the objects: nearest-neighbour search (the matcher itself) or a classifier
// trained on the database (classifier.h). With a classifier the nearest-neighbour search
// still runs, for the pose: it finds the predicted object's nearest training view.
enum class ClassifierType { kNearestNeighbour, kLsm, kSvm };

// The "matcher" block of an experiment config.
struct MatcherOptions {
  MatcherType type = MatcherType::kBruteForce;
  std::string distance;  // empty: the descriptor's default_distance()
  int k = 1;
  bool early_abandoning = true;
  int trees = 4;
  int checks = 512;
  ClassifierType classifier = ClassifierType::kNearestNeighbour;
  LsmOptions lsm;
  SvmOptions svm;

  template <class V>
  void VisitFields(V& v) {
    v("classifier", classifier,
      "what ranks the objects: nn (nearest training view), lsm (linear subspace method) or "
      "svm (C-SVC, RBF kernel); the pose always comes from the predicted object's nearest "
      "training view",
      {{"nn", ClassifierType::kNearestNeighbour},
       {"lsm", ClassifierType::kLsm},
       {"svm", ClassifierType::kSvm}});
    v("lsm", lsm, "classifier lsm: its options");
    v("svm", svm, "classifier svm: its options");
    v("type", type, "nearest-neighbour search: exact brute force or randomised kd-trees",
      {{"brute_force", MatcherType::kBruteForce}, {"kdtree", MatcherType::kKdTree}});
    v("distance", distance,
      "histogram distance: chi2, hellinger, intersection, l1 or l2; empty for the "
      "descriptor's default");
    v("k", k, "matches kept per query (top-k recognition, pose candidates)");
    v("early_abandoning", early_abandoning,
      "brute_force: stop summing a distance once it is worse than the k-th best (exact)");
    v("trees", trees, "kdtree: randomised trees");
    v("checks", checks, "kdtree: leaves examined per query histogram (more: slower, more exact)");
  }
  void Check() const;
};

// Registry names of the matcher types, sorted, and a type by name (an unknown name is an
// InputError listing the known ones).
std::vector<std::string> MatcherTypeNames();
MatcherType ParseMatcherType(std::string_view name);

// Builds the matcher `options` describe over `database`. The distance is options.distance, or
// `default_distance` (the descriptor's) when that is empty; an unknown name, or one the type
// does not support, is an InputError. `seed` seeds the kd-trees (pass a DeriveSeed of the
// experiment seed); `threads` builds them in parallel (0 = all cores), with the same result
// for every thread count.
std::unique_ptr<Matcher> CreateMatcher(const MatcherOptions& options,
                                       std::shared_ptr<const Database> database,
                                       DistanceType default_distance, uint64_t seed,
                                       int threads = 0);

}  // namespace evalrun
