#pragma once

// Exact nearest-neighbour search: every database entry is compared with the query.
//
// A plain scan streams the whole database per query (237 MB for 49 objects × 1,260 views of
// 960-bin VCSH; 15 ms on one core here, bound by memory bandwidth). Early abandoning reads
// a small fraction of it: bins are summed in blocks of 16, the query's heaviest blocks first,
// and an entry is dropped as soon as its partial distance is already worse than the k-th
// best; a pilot pass over an evenly spaced sample of entries sets a tight k-th best before the
// full pass. On VCSH-like data almost every entry is dropped after 2 blocks (1.2-1.5 ms a
// query for χ² top-1). Survivors are re-summed in bin order, so reported distances are
// bit-identical to distance.h and to a plain scan (brute_force.cc shows why abandoning never
// drops an entry that belongs in the result).
//
// The bound is the k-th best, so abandoning saves less for large k and for top-k objects
// (measured: top-20 entries 2.5 ms, top-5 objects 5 ms); where entries must be read deep
// anyway (top-20 objects) the scan notices and streams whole rows, as fast as a plain scan.
//
// No quantised (uint16/uint8) bins: measured on the same data, they were no faster than float
// with abandoning (the scan touches the same cache lines), and uint8 top-1 entries agreed
// with exact only 95-96 % of the time (objects 100 %; uint16 100 %).

#include <memory>
#include <string_view>
#include <vector>

#include "match/database.h"
#include "match/matcher.h"

namespace evalrun {

struct BruteForceOptions {
  bool early_abandoning = true;  // false: a plain scan (same results, for comparison)
};

class BruteForceMatcher final : public Matcher {
 public:
  BruteForceMatcher(std::shared_ptr<const Database> database, DistanceType distance,
                    const BruteForceOptions& options = {});

  std::string_view name() const override { return "brute_force"; }
  const BruteForceOptions& options() const { return options_; }

 protected:
  void SearchInto(const std::vector<Bins>& histograms, TopK* result) const override;

 private:
  BruteForceOptions options_;
};

}  // namespace evalrun
