#pragma once

// How sure a rate, a median or a mean of a finite set of test views is: confidence intervals.
// Pure functions; `confidence` is the two-sided coverage in (0, 1), 0.95 by default in the
// reports (report.confidence).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace evalrun {

// [low, high], in the estimate's unit; both NaN when there is nothing to estimate from.
struct Interval {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};

// The standard normal quantile: P(Z <= z) = p, for p in (0, 1) (bisection on erfc to 1e-12).
double NormalQuantile(double p);
// z with P(|Z| <= z) = confidence: 1.959964 for 0.95.
double TwoSidedZ(double confidence);

// The Wilson score interval of a proportion, successes / trials (Wilson 1927; Brown, Cai &
// DasGupta 2001 recommend it over the normal "Wald" interval, which collapses to [1, 1] at
// 60 / 60). A fraction in [0, 1]; NaN for 0 trials.
Interval WilsonInterval(size_t successes, size_t trials, double confidence);

// The difference second - first of two independent proportions (Newcombe 1998, "hybrid score"
// method 10 from the two Wilson intervals): a fraction in [-1, 1].
Interval NewcombeDifference(size_t first_successes, size_t first_trials, size_t second_successes,
                            size_t second_trials, double confidence);

// The same test cases scored twice (two pipelines, or one pipeline in two runs): the 2 x 2
// table of outcomes.
struct PairedCounts {
  size_t both = 0;         // right in both
  size_t first_only = 0;   // right in the first only
  size_t second_only = 0;  // right in the second only
  size_t neither = 0;
  size_t n() const { return both + first_only + second_only + neither; }
};

// The difference second - first of paired proportions (Newcombe 1998b, method 10: the Wilson
// intervals combined with the phi correlation of the 2 x 2 table): a fraction in [-1, 1].
Interval NewcombePairedDifference(const PairedCounts& counts, double confidence);

enum class Statistic { kMean, kMedian };

// The percentile bootstrap interval of the mean or the median of `values` (Efron & Tibshirani
// 1993, ch. 13): `resamples` resamples with replacement drawn from an RNG seeded with `seed`,
// so the same values and seed give the same interval on every machine and thread count. In
// the values' unit; NaN for no values or no resamples.
Interval BootstrapInterval(const std::vector<double>& values, Statistic statistic, int resamples,
                           double confidence, uint64_t seed);

}  // namespace evalrun
