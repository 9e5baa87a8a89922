#pragma once

// Histogram distances: pure functions of two equally long bin vectors. Every one is a distance
// in the "lower is better" sense (0 for identical histograms), so one search serves them all.
// Bins must be finite; χ², intersection and Hellinger are meant for non-negative histograms
// (Hellinger gives NaN on negative bins, which a search never returns as a match).
//
// All five are computed by the same lane-blocked loops as the searches (kernels.h), so a
// brute-force or kd-tree match reports exactly the value these functions return.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace evalrun {

// A read-only view of histogram bins (C++17 has no std::span).
struct Bins {
  const float* data = nullptr;
  size_t size = 0;

  Bins() = default;
  Bins(const float* bins, size_t count) : data(bins), size(count) {}
  Bins(const std::vector<float>& bins) : data(bins.data()), size(bins.size()) {}  // NOLINT
};

enum class DistanceType { kL1, kL2, kChiSquare, kIntersection, kHellinger };

// "l1": Σ |a_i − b_i|. PCL's recognition framework matches VFH and ESF with it
// (apps/3d_rec_framework: GlobalNNPipeline<flann::L1, …>).
float L1Distance(Bins a, Bins b);

// "l2": the Euclidean distance √Σ (a_i − b_i)². OUR-CVFH views matched by the smallest
// Euclidean distance (the large-scale OUR-CVFH paper, Sec. III).
float L2Distance(Bins a, Bins b);

// "chi2": Σ (a_i − b_i)² / (a_i + b_i), bins with a_i + b_i = 0 skipped (no factor ½). The
// VCSH paper (Wang et al. 2014, Eq. 8) matches with χ² through FLANN's kd-trees; this is
// FLANN's ChiSquareDistance. Range [0, Σa + Σb]; 2 for disjoint normalised histograms.
float ChiSquareDistance(Bins a, Bins b);

// "intersection": 1 − Σ min(a_i, b_i), i.e. one minus the CCH paper's match value
// µ(h1, h2) = Σ min(h1, h2) (Ekvall et al. 2003, Eq. 1; normaliser 1 because CCHs are
// normalised by their pair count). Lower is better: 0 for identical normalised histograms,
// 1 for disjoint ones. For histograms that each sum to 1 it equals ½ L1, so it ranks exactly
// as L1 does; it is kept so that reported values are the paper's. Evaluated as
// (1 − Σa) + Σ max(a_i − b_i, 0), algebraically the same.
float IntersectionDistance(Bins a, Bins b);

// "hellinger": √(½ Σ (√a_i − √b_i)²), in [0, 1] for normalised histograms (equals
// √(1 − Σ √(a_i b_i)) there, the Bhattacharyya-coefficient form).
float HellingerDistance(Bins a, Bins b);

// The CCH paper's match value mu(a, b) = sum_i min(a_i, b_i) (Ekvall et al. 2003, eq. 1): higher
// is better, 1 for identical normalised histograms. What the window search and the yaw vote
// compare, summed by the distances' lane-blocked loop (kernels.h) with the term min(a_i, b_i);
// IntersectionDistance is 1 - mu up to rounding (its terms are max(a_i - b_i, 0), non-negative
// for early abandoning).
double HistogramIntersection(const float* a, const float* b, size_t n);
double HistogramIntersection(const std::vector<float>& a, const std::vector<float>& b);

// The distance of `type`. Throws std::logic_error when the sizes differ (a caller's bug).
float ComputeDistance(DistanceType type, Bins a, Bins b);

// Registry names: "l1", "l2", "chi2", "intersection", "hellinger".
std::string_view DistanceName(DistanceType type);

// By registry name; an unknown name is an InputError listing the known ones.
DistanceType ParseDistance(std::string_view name);

// The registered names, sorted.
std::vector<std::string> DistanceNames();

// "chi2, hellinger, intersection, l1, l2": for error messages.
std::string DistanceNameList();

}  // namespace evalrun
