#include "stats/significance.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "util/error.h"

namespace evalrun {

double McNemarExactP(size_t first_only, size_t second_only) {
  const size_t n = first_only + second_only;
  if (n == 0) return 1.0;
  const size_t k = std::min(first_only, second_only);
  // 2 P(X <= k), X ~ Binomial(n, 1/2), summed in log space: 0.5^n underflows beyond n = 1074.
  const double log_half_n = static_cast<double>(n) * std::log(0.5);
  const double log_n_factorial = std::lgamma(static_cast<double>(n) + 1);
  double tail = 0;
  for (size_t i = 0; i <= k; ++i)
    tail += std::exp(log_n_factorial - std::lgamma(static_cast<double>(i) + 1) -
                     std::lgamma(static_cast<double>(n - i) + 1) + log_half_n);
  return std::min(1.0, 2 * tail);
}

std::vector<double> HolmAdjust(const std::vector<double>& p_values) {
  for (double p : p_values) EVALRUN_CHECK(p >= 0 && p <= 1, "a p-value is in [0, 1]");
  const size_t m = p_values.size();
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return p_values[a] < p_values[b]; });
  std::vector<double> adjusted(m);
  double running = 0;  // adjusted values never fall along the sorted order
  for (size_t rank = 0; rank < m; ++rank) {
    const double scaled = static_cast<double>(m - rank) * p_values[order[rank]];
    running = std::max(running, std::min(1.0, scaled));
    adjusted[order[rank]] = running;
  }
  return adjusted;
}

}  // namespace evalrun
