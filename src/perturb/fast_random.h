#pragma once

// Fast, seeded random numbers for per-pixel noise. A 640x480 RGB image needs about a million
// normal samples; std::normal_distribution over std::mt19937_64 costs ~15 ns each, far over the
// 1 ms per view budget, so perturbations draw one 64-bit seed from the caller's Rng and run this
// generator from it: the result is still a pure function of (view, options, rng state).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "util/random.h"

namespace evalrun::perturb_internal {

// xoshiro256++ (Blackman & Vigna, "Scrambled linear pseudorandom number generators", 2019),
// state filled by SplitMix64 as its authors recommend. All 64 output bits are usable.
class FastRng {
 public:
  explicit FastRng(uint64_t seed);
  // One draw from the caller's generator: each call of a random perturbation consumes exactly
  // one value, whatever the view holds, so a chain's streams do not shift with image content.
  static FastRng From(Rng& rng) { return FastRng(rng()); }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32 * n).
  uint32_t Below(uint32_t n) {
    return static_cast<uint32_t>(((Next() >> 32) * static_cast<uint64_t>(n)) >> 32);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

// SplitMix64 finaliser: a well-mixed 64-bit value from any input (e.g. seed + index).
uint64_t Mix64(uint64_t x);

// Standard normal samples by inverse-CDF table lookup: kNormalTableSize quantiles
// Phi^-1((i + 0.5) / size), rescaled to unit variance, indexed by 16 random bits, so one 64-bit
// draw gives four samples. The distribution is a 65,536-point discretisation of N(0, 1) with
// tails cut at 4.3 sigma (probability 1.5e-5 each side): far below what an 8-bit image or a
// millimetre depth map can resolve, at about 1 ns a sample.
inline constexpr int kNormalTableBits = 16;
inline constexpr size_t kNormalTableSize = size_t{1} << kNormalTableBits;
const float* NormalTable();

// Writes n unit-normal samples to out.
void FillNormals(FastRng& rng, float* out, size_t n);

// Samples an 8-bit output value given an 8-bit input value from any per-input distribution,
// by inverse CDF: for each input v, kQuantiles quantiles of P(out | v) at (j + 0.5) / kQuantiles,
// indexed by 12 random bits (five samples per 64-bit draw). Exact up to probabilities rounded
// to 1/4096 (outside the 1/8192 quantiles nothing is produced); built once from the CDF, it
// replaces per-value arithmetic, clipping and branches by one look-up in a 4 kB row.
class ByteSampler {
 public:
  static constexpr int kBits = 12;
  static constexpr int kQuantiles = 1 << kBits;

  // cdf(v, o) = P(out <= o | in = v), non-decreasing in o, 1 at o = 255.
  template <class Cdf>
  explicit ByteSampler(Cdf cdf) : table_(256 * static_cast<size_t>(kQuantiles)) {
    for (int v = 0; v < 256; ++v) {
      uint8_t* row = table_.data() + static_cast<size_t>(v) * kQuantiles;
      int o = 0;
      double below = cdf(v, 0);
      for (int j = 0; j < kQuantiles; ++j) {
        const double q = (j + 0.5) / kQuantiles;
        while (o < 255 && below < q) below = cdf(v, ++o);
        row[j] = static_cast<uint8_t>(o);
      }
    }
  }

  // Replaces each of the n values by a sample given it.
  void Apply(FastRng& rng, uint8_t* values, size_t n) const;

 private:
  std::vector<uint8_t> table_;
};

// Phi(x), the standard normal CDF.
inline double NormalCdf(double x) { return 0.5 * std::erfc(-x * M_SQRT1_2); }

// Phi^-1(p) for p in (0, 1): Acklam's rational approximation refined by one Halley step on
// erfc, accurate to ~1e-15. Exposed for the tests.
double InverseNormalCdf(double p);

}  // namespace evalrun::perturb_internal
