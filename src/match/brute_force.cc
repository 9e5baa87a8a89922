#include "match/brute_force.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "histogram/kernels.h"

namespace evalrun {

namespace {

using histogram_internal::AddBlock;
using histogram_internal::AlignedVector;
using histogram_internal::kLanes;
using histogram_internal::SumBlocks;
using histogram_internal::SumLanes;

// Entries of the pilot pass (evenly spaced, so every object's views are sampled).
constexpr size_t kPilotEntries = 1024;
// Entries ahead whose first blocks are prefetched: the scan order jumps within each row, which
// the hardware prefetcher does not follow, and most entries are dropped after a few blocks, so
// the scan is bound by the latency of those few cache lines (16 ahead: 2x faster than 8).
constexpr size_t kPrefetchAhead = 16;
// Blocks prefetched per entry: the mean of blocks summed per entry over the last window (about
// 2 for a top-1 search, more for top-5 objects, whose bound is looser; prefetching that deep
// there halves the time).
constexpr size_t kMaxPrefetchBlocks = 16;
// Entries per window of those statistics.
constexpr size_t kWindow = 64;
// Windows scanned plainly (whole rows in bin order, no abandoning) once the entries of a window
// needed more than 1 / kPlainFraction of their blocks on average: caps a loose-bound search
// (top-20 objects) near a plain scan's time, 16 ms, where it took 38 ms. Measured best of
// 2, 4, 8.
constexpr size_t kPlainFraction = 4;
constexpr size_t kPlainWindows = 15;
// Blocks summed before the first abandoning check and between later ones. On VCSH-like data
// almost every entry of a top-1 search is dropped at the first check (2.1 blocks an entry on
// average), so the scan reads about 2 of a row's 60 cache lines; a check costs about one
// block, so later checks are sparser. Measured on 49 × 1,260 × 960 bins, χ² top-1: 1.2-1.5 ms
// a query, against 6-9 ms with a first check after 4 blocks.
constexpr size_t kFirstCheckBlocks = 2;
constexpr size_t kLaterCheckBlocks = 4;

// One query histogram, ready for a scan.
struct PreparedQuery {
  AlignedVector<float> values;   // M::Prepare(bin), zero-padded to stride, bin order
  AlignedVector<float> ordered;  // the same blocks in scan order
  std::vector<uint32_t> order;   // scan position -> offset of that block in a row
  float offset = 0;              // IntersectionMetric's 1 − Σq
};

// Scan order: blocks by decreasing query mass (ties by position). Where the query has mass, a
// wrong entry differs most, so its partial distance crosses the bound after few blocks.
template <typename M>
PreparedQuery Prepare(Bins query, size_t stride) {
  const size_t blocks = stride / kLanes;
  AlignedVector<float> raw(stride, 0.0f);
  std::copy(query.data, query.data + query.size, raw.begin());
  PreparedQuery prepared;
  prepared.values.resize(stride);
  for (size_t i = 0; i < stride; ++i) prepared.values[i] = M::Prepare(raw[i]);
  prepared.offset = histogram_internal::QueryOffset(raw.data(), blocks);

  std::vector<float> mass(blocks, 0.0f);
  for (size_t i = 0; i < stride; ++i) mass[i / kLanes] += std::fabs(raw[i]);
  std::vector<uint32_t> by_mass(blocks);
  std::iota(by_mass.begin(), by_mass.end(), 0u);
  std::stable_sort(by_mass.begin(), by_mass.end(),
                   [&](uint32_t a, uint32_t b) { return mass[a] > mass[b]; });
  prepared.order.resize(blocks);
  prepared.ordered.resize(stride);
  for (size_t position = 0; position < blocks; ++position) {
    const size_t begin = by_mass[position] * kLanes;
    prepared.order[position] = static_cast<uint32_t>(begin);
    std::copy_n(prepared.values.begin() + begin, kLanes,
                prepared.ordered.begin() + position * kLanes);
  }
  return prepared;
}

// Whether an entry survives: Σ Term in scan order, giving up (false) once Finish(partial ×
// slack) exceeds `bound`. `summed` is the number of blocks read.
//
// Why `slack`: this sum adds the same terms as the bin-order sum the distance is defined by,
// in another order, so the two differ by rounding. Both are sums of n >= 0 terms, each within
// γ = h·u (h = blocks + 4 additions deep, u = 2⁻²⁴) of the exact sum S relative to S, and a
// partial sum is at most S; so bin-order total >= partial × (1 − γ)/(1 + γ) >= partial × slack
// with slack = 1 − 8·h·u. An entry dropped here therefore has a bin-order distance above the
// bound too: abandoning never changes a result.
template <typename M>
inline bool Survives(const PreparedQuery& q, const float* row, size_t blocks, float slack,
                     float bound, size_t* summed) {
  histogram_internal::Lanes lanes = {};
  const float* values = q.ordered.data();
  const uint32_t* order = q.order.data();
  size_t b = 0;
  size_t step = kFirstCheckBlocks;
  while (b < blocks) {
    const size_t end = std::min(b + step, blocks);
    for (; b < end; ++b) AddBlock<M>(values + b * kLanes, row + order[b], &lanes);
    if (M::Finish(SumLanes(lanes) * slack, q.offset) > bound) {
      *summed = b;
      return false;
    }
    step = kLaterCheckBlocks;
  }
  *summed = b;
  return true;
}

inline void Prefetch(const float* row, const PreparedQuery& q, size_t count) {
  for (size_t b = 0; b < count; ++b) __builtin_prefetch(row + q.order[b]);
}

float AbandonSlack(size_t blocks) {
  return 1.0f - 8.0f * static_cast<float>(blocks + 4) * std::ldexp(1.0f, -24);
}

// The scan of one query histogram into `top`.
template <typename M>
void Scan(const Database& database, const PreparedQuery& q, int32_t histogram, bool abandon,
          TopK* top) {
  const size_t count = database.size();
  const size_t blocks = database.stride() / kLanes;
  // The whole row in bin order: the distance's defined value.
  const auto offer = [&](size_t i) {
    top->Offer(M::Finish(SumBlocks<M>(q.values.data(), database.row(i), blocks), q.offset),
               static_cast<uint32_t>(i), histogram);
  };
  if (!abandon) {
    for (size_t i = 0; i < count; ++i) offer(i);
    return;
  }
  const float slack = AbandonSlack(blocks);
  // Blocks summed per entry, totalled over a window of entries (integers: a float running
  // mean is a serial dependency per entry that cost a top-1 scan 30 %).
  size_t window_sum = 0;
  const auto evaluate = [&](size_t i) {
    size_t summed;
    const bool survived = Survives<M>(q, database.row(i), blocks, slack,
                                      top->BoundFor(static_cast<uint32_t>(i)), &summed);
    window_sum += summed;
    if (survived) offer(i);
  };
  const size_t pilot_step = std::max<size_t>(1, count / kPilotEntries);
  for (size_t i = pilot_step / 2; i < count; i += pilot_step) evaluate(i);

  size_t depth = std::min(kFirstCheckBlocks, blocks);
  size_t plain_windows = 0;
  for (size_t begin = 0; begin < count; begin += kWindow) {
    const size_t end = std::min(begin + kWindow, count);
    if (plain_windows > 0) {
      --plain_windows;
      for (size_t i = begin; i < end; ++i) offer(i);
      continue;
    }
    window_sum = 0;
    for (size_t i = begin; i < end; ++i) {
      if (i + kPrefetchAhead < count) Prefetch(database.row(i + kPrefetchAhead), q, depth);
      evaluate(i);
    }
    const size_t mean = (window_sum + (end - begin) / 2) / (end - begin);
    depth = std::min({std::max(mean, kFirstCheckBlocks), kMaxPrefetchBlocks, blocks});
    // When entries are read this deep anyway (a loose bound: many results, top-k objects),
    // streaming whole rows in order is faster than jumping; probe again after a while.
    if (mean * kPlainFraction > blocks) plain_windows = kPlainWindows;
  }
}

}  // namespace

BruteForceMatcher::BruteForceMatcher(std::shared_ptr<const Database> database,
                                     DistanceType distance, const BruteForceOptions& options)
    : Matcher(std::move(database), distance), options_(options) {}

void BruteForceMatcher::SearchInto(const std::vector<Bins>& histograms, TopK* result) const {
  const Database& db = database();
  histogram_internal::WithMetric(distance(), [&](auto metric) {
    using M = decltype(metric);
    for (size_t h = 0; h < histograms.size(); ++h)
      Scan<M>(db, Prepare<M>(histograms[h], db.stride()), static_cast<int32_t>(h),
              options_.early_abandoning, result);
  });
}

}  // namespace evalrun
