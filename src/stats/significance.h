#pragma once

// Is one pipeline's rate really higher than another's on the same test cases? Paired tests.

#include <cstddef>
#include <vector>

namespace evalrun {

// The exact (binomial) two-sided McNemar test of paired right/wrong outcomes (McNemar 1947;
// Fagerland, Lydersen & Laake 2013 for the exact form): only the discordant cases count, and
// under "no difference" each of the first_only + second_only is a fair coin. The p-value in
// [0, 1]; 1 when there is no discordant case.
double McNemarExactP(size_t first_only, size_t second_only);

// Holm's step-down adjustment of p-values for testing them together (Holm 1979): controls the
// chance of any false "significant" at the level the adjusted values are held to. Returns the
// adjusted values in the input's order, each in [0, 1] and never below its raw value.
std::vector<double> HolmAdjust(const std::vector<double>& p_values);

}  // namespace evalrun
