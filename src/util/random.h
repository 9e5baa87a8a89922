#pragma once

#include <cstdint>
#include <initializer_list>
#include <random>
#include <string_view>

namespace evalrun {

// The one RNG type. std::mt19937_64 is specified bit-exactly by the standard, so a seed gives
// the same stream everywhere; the distributions are implementation-defined, which is why
// results are reproducible per build, not across standard libraries.
using Rng = std::mt19937_64;

// A seed derived from the experiment seed and the names of the stage/object/view/condition it
// is for (DESIGN.md "Determinism"): the same parts always give the same stream, whatever the
// thread count or the order trials run in.
uint64_t DeriveSeed(uint64_t experiment_seed, std::initializer_list<std::string_view> parts);

inline Rng MakeRng(uint64_t experiment_seed, std::initializer_list<std::string_view> parts) {
  return Rng(DeriveSeed(experiment_seed, parts));
}

}  // namespace evalrun
