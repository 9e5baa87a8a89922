#pragma once

// Approximate nearest-neighbour search with randomised kd-trees (Silpa-Anan & Hartley 2008),
// the algorithm of FLANN's KDTreeIndex (Muja & Lowe 2009), which the VCSH paper matches with.
//
// Why not FLANN itself: FLANN 1.9's KDTreeIndex shuffles the points of every tree with a
// std::mt19937 seeded from std::random_device (kdtree_index.h, buildIndexImpl), so
// flann::seed_random cannot make two builds equal, and an approximate search over a different
// forest returns different matches: a run and its shards or its resume would disagree. This is
// the same algorithm with every draw from our seeded Rng:
//   build  per tree, shuffle the points; split each node at the mean of the dimension chosen
//          at random among the 5 of highest variance, estimated from the node's first 100
//          (shuffled) points, as FLANN does; leaves hold one point.
//   search descend every tree to a leaf, queueing the branches not taken by their distance
//          bound; then pop branches best-first, across all trees, until `checks` leaves have
//          been compared (each point once, though it is in every tree).
// The distance of a compared leaf is exact (kernels.h, with early abandoning), so results are
// what distance.h gives; only whether the true nearest entry is found is approximate.
//
// Thread safety: built once in the constructor (trees in parallel, same forest for every
// thread count); Search is const and keeps all its state on the stack, so any number of
// threads may search one matcher at once.

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "match/database.h"
#include "match/matcher.h"

namespace evalrun {

struct KdTreeOptions {
  int trees = 4;
  int checks = 512;   // leaves compared per query histogram
  uint64_t seed = 1;  // the forest is a function of (database, trees, seed)
  int threads = 0;    // for building; 0 = all cores
};

// Distances a kd-tree can bound per dimension: l1, l2, chi2, hellinger (not intersection,
// whose per-bin term max(q − x, 0) bounds nothing on one side of a split).
bool KdTreeSupports(DistanceType distance);

class KdTreeMatcher final : public Matcher {
 public:
  // Throws InputError for a distance KdTreeSupports rejects.
  KdTreeMatcher(std::shared_ptr<const Database> database, DistanceType distance,
                const KdTreeOptions& options = {});

  std::string_view name() const override { return "kdtree"; }
  const KdTreeOptions& options() const { return options_; }
  double build_seconds() const { return build_seconds_; }

  // A matcher over the same forest that compares up to `checks` leaves: a sweep over checks
  // without rebuilding. The forest is shared (immutable), so both stay valid on their own.
  std::unique_ptr<KdTreeMatcher> WithChecks(int checks) const;

 protected:
  void SearchInto(const std::vector<Bins>& histograms, TopK* result) const override;

 private:
  // An inner node splits at bins[feature] < cut (left) / >= cut (right); a leaf (left < 0)
  // holds the entry `feature`. Children are indices into the same tree's node vector.
  struct Node {
    int32_t left;
    int32_t right;
    int32_t feature;
    float cut;
  };

  using Forest = std::vector<std::vector<Node>>;

  KdTreeMatcher(const KdTreeMatcher& other, int checks);
  std::vector<Node> BuildTree(int tree) const;

  KdTreeOptions options_;
  std::shared_ptr<const Forest> trees_;
  double build_seconds_ = 0;
};

}  // namespace evalrun
