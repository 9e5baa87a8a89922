#include "util/random.h"

#include "util/hash.h"

namespace evalrun {

uint64_t DeriveSeed(uint64_t experiment_seed, std::initializer_list<std::string_view> parts) {
  Hasher hasher;
  hasher.Add(experiment_seed);
  for (std::string_view part : parts) hasher.Add(part);
  return hasher.Digest();
}

}  // namespace evalrun
