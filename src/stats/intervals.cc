#include "stats/intervals.h"

#include <algorithm>
#include <cmath>

#include "metrics/aggregate.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckConfidence(double confidence) {
  EVALRUN_CHECK(confidence > 0 && confidence < 1, "a confidence level is in (0, 1)");
}

// A uniform index below `n` from one 64-bit draw, the same on every standard library, unlike
// std::uniform_int_distribution; the modulo's bias, n / 2^64, is far below anything a
// bootstrap can see.
size_t DrawIndex(Rng& rng, size_t n) { return static_cast<size_t>(rng() % n); }

// The median as Summarize defines it (the mean of the middle two when even), reordering `values`.
double MedianInPlace(std::vector<double>& values) {
  const size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(half), values.end());
  const double upper = values[half];
  if (values.size() % 2) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + static_cast<long>(half));
  return 0.5 * (lower + upper);
}

}  // namespace

double NormalQuantile(double p) {
  EVALRUN_CHECK(p > 0 && p < 1, "a normal quantile needs p in (0, 1)");
  // P(Z <= z) = erfc(-z / sqrt 2) / 2 rises with z; 200 halvings of [-40, 40] reach 1e-12.
  double low = -40, high = 40;
  for (int i = 0; i < 200 && high - low > 1e-12; ++i) {
    const double mid = 0.5 * (low + high);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

double TwoSidedZ(double confidence) {
  CheckConfidence(confidence);
  return NormalQuantile(0.5 + 0.5 * confidence);
}

Interval WilsonInterval(size_t successes, size_t trials, double confidence) {
  EVALRUN_CHECK(successes <= trials, "successes cannot exceed trials");
  const double z = TwoSidedZ(confidence);
  if (trials == 0) return {};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // At 0 or n successes one bound is exactly the estimate; rounding must not move it past.
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half),
          successes == trials ? 1.0 : std::min(1.0, centre + half)};
}

Interval NewcombeDifference(size_t first_successes, size_t first_trials, size_t second_successes,
                            size_t second_trials, double confidence) {
  const Interval first = WilsonInterval(first_successes, first_trials, confidence);
  const Interval second = WilsonInterval(second_successes, second_trials, confidence);
  if (first_trials == 0 || second_trials == 0) return {};
  const double p1 = static_cast<double>(first_successes) / static_cast<double>(first_trials);
  const double p2 = static_cast<double>(second_successes) / static_cast<double>(second_trials);
  const double d = p2 - p1;
  return {std::max(-1.0, d - std::hypot(p2 - second.low, first.high - p1)),
          std::min(1.0, d + std::hypot(second.high - p2, p1 - first.low))};
}

Interval NewcombePairedDifference(const PairedCounts& counts, double confidence) {
  const size_t n = counts.n();
  const size_t first_right = counts.both + counts.first_only;
  const size_t second_right = counts.both + counts.second_only;
  const Interval first = WilsonInterval(first_right, n, confidence);
  const Interval second = WilsonInterval(second_right, n, confidence);
  if (n == 0) return {};
  const double total = static_cast<double>(n);
  const double p1 = static_cast<double>(first_right) / total;
  const double p2 = static_cast<double>(second_right) / total;
  // phi of the 2 x 2 table, with Newcombe's continuity correction of a positive association;
  // 0 when a margin is empty.
  const double a = static_cast<double>(counts.both), b = static_cast<double>(counts.first_only);
  const double c = static_cast<double>(counts.second_only), d = static_cast<double>(counts.neither);
  const double margins = (a + b) * (c + d) * (a + c) * (b + d);
  const double association = a * d - b * c;
  double phi = 0;
  if (margins > 0) {
    const double corrected = association > total / 2 ? association - total / 2
                             : association < 0       ? association
                                                     : 0.0;
    phi = corrected / std::sqrt(margins);
  }
  const double diff = p2 - p1;
  const auto spread = [phi](double x, double y) {
    return std::sqrt(std::max(0.0, x * x - 2 * phi * x * y + y * y));
  };
  return {std::max(-1.0, diff - spread(p2 - second.low, first.high - p1)),
          std::min(1.0, diff + spread(second.high - p2, p1 - first.low))};
}

Interval BootstrapInterval(const std::vector<double>& values, Statistic statistic, int resamples,
                           double confidence, uint64_t seed) {
  CheckConfidence(confidence);
  if (values.empty() || resamples <= 0) return {};
  // Drawn from the sorted values, so the interval depends on the multiset alone, not on the
  // order the trials were scored or merged in.
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  Rng rng(seed);
  std::vector<double> sample(values.size());
  std::vector<double> estimates;
  estimates.reserve(static_cast<size_t>(resamples));
  for (int r = 0; r < resamples; ++r) {
    for (double& value : sample) value = sorted[DrawIndex(rng, sorted.size())];
    if (statistic == Statistic::kMedian) {
      estimates.push_back(MedianInPlace(sample));
    } else {
      // Sorted before summing, as Summarize does, so the order of the draws cannot matter.
      std::sort(sample.begin(), sample.end());
      double sum = 0;
      for (double value : sample) sum += value;
      estimates.push_back(sum / static_cast<double>(sample.size()));
    }
  }
  std::sort(estimates.begin(), estimates.end());
  const double tail = 50 * (1 - confidence);  // percent in each tail
  return {PercentileOfSorted(estimates, tail), PercentileOfSorted(estimates, 100 - tail)};
}

}  // namespace evalrun
