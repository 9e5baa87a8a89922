#include "perturb/fast_random.h"

#include <cmath>
#include <vector>

namespace evalrun::perturb_internal {

uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

FastRng::FastRng(uint64_t seed) {
  // The SplitMix64 sequence: Mix64 adds the increment itself.
  for (uint64_t& word : s_) {
    word = Mix64(seed);
    seed += 0x9e3779b97f4a7c15ULL;
  }
  // xoshiro must not start from the all-zero state; SplitMix64 output never is, but be sure.
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
}

double InverseNormalCdf(double p) {
  // P. J. Acklam, "An algorithm for computing the inverse normal cumulative distribution
  // function" (2003): relative error 1.15e-9, then one Halley step.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - kLow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

const float* NormalTable() {
  static const std::vector<float>* table = [] {
    std::vector<double> q(kNormalTableSize);
    double sum_sq = 0;
    for (size_t i = 0; i < kNormalTableSize; ++i) {
      q[i] = InverseNormalCdf((static_cast<double>(i) + 0.5) / kNormalTableSize);
      sum_sq += q[i] * q[i];
    }
    // The discretised, truncated distribution has a variance slightly below 1; rescaling makes
    // sigma exact, which the noise-level tests and the sweeps rely on.
    const double scale = 1.0 / std::sqrt(sum_sq / kNormalTableSize);
    auto* out = new std::vector<float>(kNormalTableSize);
    for (size_t i = 0; i < kNormalTableSize; ++i) (*out)[i] = static_cast<float>(q[i] * scale);
    return out;
  }();
  return table->data();
}

void ByteSampler::Apply(FastRng& rng, uint8_t* values, size_t n) const {
  const uint8_t* const table = table_.data();
  constexpr uint64_t kMask = kQuantiles - 1;
  const auto sample = [table](uint8_t v, uint64_t bits) {
    return table[(static_cast<size_t>(v) << kBits) | (bits & kMask)];
  };
  size_t i = 0;
  for (; i + 5 <= n; i += 5) {
    const uint64_t r = rng.Next();
    values[i] = sample(values[i], r);
    values[i + 1] = sample(values[i + 1], r >> 12);
    values[i + 2] = sample(values[i + 2], r >> 24);
    values[i + 3] = sample(values[i + 3], r >> 36);
    values[i + 4] = sample(values[i + 4], r >> 48);
  }
  for (uint64_t r = rng.Next(); i < n; ++i, r >>= 12) values[i] = sample(values[i], r);
}

void FillNormals(FastRng& rng, float* out, size_t n) {
  const float* table = NormalTable();
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const uint64_t r = rng.Next();
    out[i] = table[r & 0xffff];
    out[i + 1] = table[(r >> 16) & 0xffff];
    out[i + 2] = table[(r >> 32) & 0xffff];
    out[i + 3] = table[r >> 48];
  }
  if (i < n) {
    uint64_t r = rng.Next();
    for (; i < n; ++i, r >>= 16) out[i] = table[r & 0xffff];
  }
}

}  // namespace evalrun::perturb_internal
