#include "histogram/distance.h"

#include <algorithm>
#include <string>

#include "histogram/kernels.h"
#include "util/error.h"

namespace evalrun {

namespace {

using histogram_internal::kLanes;

// The kernels' sum over unpadded inputs: whole blocks in place, the tail copied into
// zero-padded blocks (Term(0, 0) = 0, so this is exactly the padded database row's sum).
template <typename M>
float Evaluate(Bins a, Bins b) {
  EVALRUN_CHECK(a.size == b.size, "histograms of " + std::to_string(a.size) + " and " +
                                      std::to_string(b.size) + " bins");
  histogram_internal::Lanes lanes = {};
  histogram_internal::Lanes sum_lanes = {};
  float raw[kLanes], q[kLanes], x[kLanes];
  for (size_t begin = 0; begin < a.size; begin += kLanes) {
    const size_t count = std::min(kLanes, a.size - begin);
    if (count == kLanes) {
      std::copy_n(a.data + begin, kLanes, raw);
      std::copy_n(b.data + begin, kLanes, x);
    } else {
      std::fill_n(raw, kLanes, 0.0f);
      std::fill_n(x, kLanes, 0.0f);
      std::copy_n(a.data + begin, count, raw);
      std::copy_n(b.data + begin, count, x);
    }
    for (size_t j = 0; j < kLanes; ++j) q[j] = M::Prepare(raw[j]);
    for (int k = 0; k < 4; ++k) sum_lanes.quarter[k] += histogram_internal::Load4(raw + 4 * k);
    histogram_internal::AddBlock<M>(q, x, &lanes);
  }
  // The same offset QueryOffset computes for a padded query.
  const float offset = 1.0f - histogram_internal::SumLanes(sum_lanes);
  return M::Finish(histogram_internal::SumLanes(lanes), offset);
}

struct NamedDistance {
  const char* name;
  DistanceType type;
};

// Sorted by name.
constexpr NamedDistance kDistances[] = {
    {"chi2", DistanceType::kChiSquare},
    {"hellinger", DistanceType::kHellinger},
    {"intersection", DistanceType::kIntersection},
    {"l1", DistanceType::kL1},
    {"l2", DistanceType::kL2},
};

}  // namespace

float L1Distance(Bins a, Bins b) { return Evaluate<histogram_internal::L1Metric>(a, b); }
float L2Distance(Bins a, Bins b) { return Evaluate<histogram_internal::L2Metric>(a, b); }
float ChiSquareDistance(Bins a, Bins b) {
  return Evaluate<histogram_internal::ChiSquareMetric>(a, b);
}
float IntersectionDistance(Bins a, Bins b) {
  return Evaluate<histogram_internal::IntersectionMetric>(a, b);
}
float HellingerDistance(Bins a, Bins b) {
  return Evaluate<histogram_internal::HellingerMetric>(a, b);
}

float ComputeDistance(DistanceType type, Bins a, Bins b) {
  return histogram_internal::WithMetric(
      type, [&](auto metric) { return Evaluate<decltype(metric)>(a, b); });
}

std::string_view DistanceName(DistanceType type) {
  for (const auto& entry : kDistances)
    if (entry.type == type) return entry.name;
  EVALRUN_CHECK(false, "unnamed distance type");
  return "";
}

DistanceType ParseDistance(std::string_view name) {
  for (const auto& entry : kDistances)
    if (name == entry.name) return entry.type;
  throw InputError("unknown distance \"" + std::string(name) + "\": expected one of " +
                   DistanceNameList());
}

std::vector<std::string> DistanceNames() {
  std::vector<std::string> names;
  for (const auto& entry : kDistances) names.emplace_back(entry.name);
  return names;
}

std::string DistanceNameList() {
  std::string list;
  for (const auto& entry : kDistances) list += (list.empty() ? "" : ", ") + std::string(entry.name);
  return list;
}

double HistogramIntersection(const float* a, const float* b, size_t n) {
  return histogram_internal::SumUnpadded<histogram_internal::MinMetric>(a, b, n);
}

double HistogramIntersection(const std::vector<float>& a, const std::vector<float>& b) {
  EVALRUN_CHECK(a.size() == b.size(), "histograms of one size expected");
  return HistogramIntersection(a.data(), b.data(), a.size());
}

}  // namespace evalrun
