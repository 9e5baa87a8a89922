#include "stats/sample_size.h"

#include <cmath>

#include "stats/intervals.h"
#include "util/error.h"

namespace evalrun {
namespace {

double PowerZ(double power) {
  EVALRUN_CHECK(power > 0 && power < 1, "power is in (0, 1)");
  return NormalQuantile(power);
}

size_t Views(double views) {
  // A tiny tolerance: 311.99999999 from rounding means 312, not 313.
  return static_cast<size_t>(std::ceil(views - 1e-9));
}

}  // namespace

size_t ViewsToDetectUnpaired(double rate, double delta, double confidence, double power) {
  const double other = rate + delta;
  EVALRUN_CHECK(delta != 0 && rate >= 0 && rate <= 1 && other >= 0 && other <= 1,
                "rates in [0, 1] and a non-zero difference");
  const double mean = 0.5 * (rate + other);
  const double root = TwoSidedZ(confidence) * std::sqrt(2 * mean * (1 - mean)) +
                      PowerZ(power) * std::sqrt(rate * (1 - rate) + other * (1 - other));
  return Views(root * root / (delta * delta));
}

size_t ViewsToDetectPaired(double discordant, double delta, double confidence, double power) {
  EVALRUN_CHECK(delta != 0 && discordant > std::abs(delta) && discordant <= 1,
                "a discordant share in (|delta|, 1]");
  const double root = TwoSidedZ(confidence) * std::sqrt(discordant) +
                      PowerZ(power) * std::sqrt(discordant - delta * delta);
  return Views(root * root / (delta * delta));
}

}  // namespace evalrun
