#pragma once

// Internal to src/histogram and src/match (the searches): the per-bin terms of each distance and
// the loops that sum them.
//
// Every distance is Finish(Σ_i Term(q_i, x_i)) with Term >= 0 for finite inputs, so partial
// sums only grow and a search can stop summing ("early abandoning") once the partial distance
// is already worse than the k-th best. Sums run in 16 lanes (lane j adds bins j, j+16, j+32 …)
// reduced by a fixed tree, nothing reassociated, so a distance has the same bits in every
// caller (the pure functions of distance.h, the brute-force scan and the kd-tree all use these
// loops). Database rows are zero-padded to whole blocks of 16; every Term(0, 0) is 0, so
// padding changes no sum. Each metric's scalar Term is the kd-tree's per-dimension bound.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "histogram/distance.h"

namespace evalrun::histogram_internal {

inline constexpr size_t kLanes = 16;

// Terms are computed on 4-float GCC/Clang vectors (one SSE register, the x86-64 baseline), four
// per block of 16: branch-free by construction (the auto-vectoriser turned χ²'s selects into
// branches, whose mispredictions on zero bins cost 4x). Each lane is plain IEEE arithmetic.
typedef float Float4 __attribute__((vector_size(16)));

inline Float4 Load4(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

// The 16 lane sums: lane j is quarter j / 4, element j % 4.
struct Lanes {
  Float4 quarter[4] = {};
};

// Σ |q − x|.
struct L1Metric {
  static float Prepare(float q) { return q; }
  static float Term(float q, float x) { return std::fabs(q - x); }
  static Float4 Term(Float4 q, Float4 x) {
    const Float4 d = q - x;
    return d < 0 ? -d : d;
  }
  static float Finish(float sum, float /*offset*/) { return sum; }
};

// √Σ (q − x)².
struct L2Metric {
  static float Prepare(float q) { return q; }
  static float Term(float q, float x) {
    const float d = q - x;
    return d * d;
  }
  static Float4 Term(Float4 q, Float4 x) {
    const Float4 d = q - x;
    return d * d;
  }
  static float Finish(float sum, float /*offset*/) { return std::sqrt(sum); }
};

// Σ (q − x)² / (q + x) over the bins with q + x > 0. Both selects come before the division,
// so no lane divides by zero.
struct ChiSquareMetric {
  static float Prepare(float q) { return q; }
  static float Term(float q, float x) {
    const float d = q - x;
    const float s = q + x;
    return s > 0.0f ? d * d / s : 0.0f;
  }
  static Float4 Term(Float4 q, Float4 x) {
    const Float4 d = q - x;
    const Float4 s = q + x;
    const auto used = s > 0;
    const Float4 zero = {};
    const Float4 one = zero + 1.0f;
    return (used ? d * d : zero) / (used ? s : one);
  }
  static float Finish(float sum, float /*offset*/) { return sum; }
};

// 1 − Σ min(q, x), summed as (1 − Σq) + Σ max(q − x, 0): algebraically equal, and the terms
// are >= 0 so partial sums only grow. `offset` is 1 − Σq (QueryOffset).
struct IntersectionMetric {
  static float Prepare(float q) { return q; }
  static float Term(float q, float x) { return q > x ? q - x : 0.0f; }
  static Float4 Term(Float4 q, Float4 x) {
    const Float4 zero = {};
    return q > x ? q - x : zero;
  }
  static float Finish(float sum, float offset) { return offset + sum; }
};

// Σ min(q, x): the CCH paper's match value µ (Ekvall et al. 2003, eq. 1), higher is better. Not a
// distance of the registry (IntersectionMetric is, as 1 − µ with non-negative terms): the
// window search and the yaw vote sum it in these lanes too, so one loop computes both.
struct MinMetric {
  static float Prepare(float q) { return q; }
  static float Term(float q, float x) { return q < x ? q : x; }
  static Float4 Term(Float4 q, Float4 x) { return q < x ? q : x; }
  static float Finish(float sum, float /*offset*/) { return sum; }
};

// √(½ Σ (√q − √x)²); the query is prepared as √q once.
struct HellingerMetric {
  static float Prepare(float q) { return std::sqrt(q); }
  static float Term(float sqrt_q, float x) {
    const float d = sqrt_q - std::sqrt(x);
    return d * d;
  }
  static Float4 Term(Float4 sqrt_q, Float4 x) {
    Float4 root;
    for (int j = 0; j < 4; ++j) root[j] = std::sqrt(x[j]);  // sqrtps (-fno-math-errno)
    const Float4 d = sqrt_q - root;
    return d * d;
  }
  static float Finish(float sum, float /*offset*/) { return std::sqrt(0.5f * sum); }
};

// Calls body(Metric{}) with the metric struct of `type`.
template <typename Body>
decltype(auto) WithMetric(DistanceType type, Body&& body) {
  switch (type) {
    case DistanceType::kL1:
      return body(L1Metric{});
    case DistanceType::kL2:
      return body(L2Metric{});
    case DistanceType::kChiSquare:
      return body(ChiSquareMetric{});
    case DistanceType::kIntersection:
      return body(IntersectionMetric{});
    case DistanceType::kHellinger:
      break;
  }
  return body(HellingerMetric{});
}

// The fixed reduction of the 16 lanes: pairwise, always in the same order.
inline float SumLanes(const Lanes& lanes) {
  float t[kLanes];
  std::memcpy(t, lanes.quarter, sizeof(t));
  for (size_t width = kLanes / 2; width > 0; width /= 2)
    for (size_t j = 0; j < width; ++j) t[j] += t[j + width];
  return t[0];
}

// lanes += Term(q[j], x[j]) for one block of 16.
template <typename M>
inline void AddBlock(const float* q, const float* x, Lanes* lanes) {
  for (int k = 0; k < 4; ++k) lanes->quarter[k] += M::Term(Load4(q + 4 * k), Load4(x + 4 * k));
}

// Σ Term over `blocks` whole blocks in bin order. `q` is prepared (M::Prepare) and padded.
template <typename M>
inline float SumBlocks(const float* q, const float* x, size_t blocks) {
  Lanes lanes = {};
  for (size_t b = 0; b < blocks; ++b) AddBlock<M>(q + b * kLanes, x + b * kLanes, &lanes);
  return SumLanes(lanes);
}

// As SumBlocks, but gives up (returns false) as soon as the partial distance is worse than
// `bound`: exact, because the bin-order partial sum never exceeds the bin-order total.
// Checks every kCheckBlocks blocks: a check (lane reduction + compare) costs about a block.
inline constexpr size_t kCheckBlocks = 4;

template <typename M>
inline bool SumBlocksBounded(const float* q, const float* x, size_t blocks, float offset,
                             float bound, float* sum) {
  Lanes lanes = {};
  size_t b = 0;
  while (b < blocks) {
    const size_t end = b + kCheckBlocks < blocks ? b + kCheckBlocks : blocks;
    for (; b < end; ++b) AddBlock<M>(q + b * kLanes, x + b * kLanes, &lanes);
    if (b < blocks && M::Finish(SumLanes(lanes), offset) > bound) return false;
  }
  *sum = SumLanes(lanes);
  return true;
}

// Σ Term over n unpadded bins, exactly as over zero-padded blocks: whole blocks in place, the
// tail copied into one zero-padded block (Term(0, 0) = 0).
template <typename M>
inline float SumUnpadded(const float* q, const float* x, size_t n) {
  Lanes lanes = {};
  const size_t whole = n / kLanes;
  for (size_t b = 0; b < whole; ++b) AddBlock<M>(q + b * kLanes, x + b * kLanes, &lanes);
  if (const size_t tail = n - whole * kLanes; tail > 0) {
    float q_tail[kLanes] = {}, x_tail[kLanes] = {};
    std::memcpy(q_tail, q + whole * kLanes, tail * sizeof(float));
    std::memcpy(x_tail, x + whole * kLanes, tail * sizeof(float));
    AddBlock<M>(q_tail, x_tail, &lanes);
  }
  return SumLanes(lanes);
}

// 1 − Σq over the padded query, summed like a distance (IntersectionMetric's offset).
inline float QueryOffset(const float* q, size_t blocks) {
  Lanes lanes = {};
  for (size_t b = 0; b < blocks; ++b)
    for (int k = 0; k < 4; ++k) lanes.quarter[k] += Load4(q + b * kLanes + 4 * k);
  return 1.0f - SumLanes(lanes);
}

}  // namespace evalrun::histogram_internal
