#include "pose/yaw_vote.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "geometry/angles.h"

namespace evalrun {
namespace {

constexpr double kTwoPi = 2 * M_PI;
constexpr double kKernelReach = 5.0;  // sigmas: exp(-12.5) < 4e-6 of the peak beyond

double Wrap(double angle) {
  double a = std::fmod(angle, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a >= kTwoPi ? 0.0 : a;
}

void CheckInputs(const std::vector<double>& match, const std::vector<double>& yaw_rad) {
  if (match.empty() || match.size() != yaw_rad.size())
    throw std::invalid_argument("EstimateYaw: one match value per training yaw expected");
  for (size_t i = 0; i < match.size(); ++i) {
    if (!std::isfinite(match[i]) || match[i] < 0)
      throw std::invalid_argument("EstimateYaw: match values must be finite and >= 0");
    if (!std::isfinite(yaw_rad[i]))
      throw std::invalid_argument("EstimateYaw: training yaws must be finite");
  }
}

// Modes of a circular sequence: local maxima (v[j] > v[j - 1] and v[j] >= v[j + 1], a
// plateau's first sample) whose prominence is at least `min_prominence` of max - min.
std::vector<size_t> CircularModes(const std::vector<double>& v, double min_prominence) {
  const size_t n = v.size();
  if (n == 1) return {0};
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double threshold = min_prominence * (*hi - *lo);
  std::vector<size_t> modes;
  for (size_t j = 0; j < n; ++j) {
    if (!(v[j] > v[(j + n - 1) % n] && v[j] >= v[(j + 1) % n])) continue;
    // The lowest value on the way to a higher one, each way round (or all the way round).
    double base[2];
    for (int side = 0; side < 2; ++side) {
      double low = v[j];
      for (size_t step = 1; step < n; ++step) {
        const size_t i = side == 0 ? (j + n - step % n) % n : (j + step) % n;
        if (v[i] > v[j]) break;
        low = std::min(low, v[i]);
      }
      base[side] = low;
    }
    if (v[j] - std::max(base[0], base[1]) >= threshold) modes.push_back(j);
  }
  return modes;
}

// The second mode: the largest of `maxima` (indices into `v`, angles `angle(j)`) at least
// `min_separation_rad` from the estimate; then the confidence.
template <typename Angle>
void PickSecondMode(const std::vector<double>& v, const std::vector<size_t>& maxima, Angle angle,
                    size_t best, double min_separation_rad, YawEstimate* estimate) {
  for (size_t j : maxima) {
    if (j == best || YawDifferenceRad(angle(j), estimate->best.yaw_rad) < min_separation_rad)
      continue;
    if (!estimate->second || v[j] > estimate->second->value)
      estimate->second = YawMode{angle(j), v[j]};
  }
  const double second = estimate->second ? estimate->second->value : estimate->mean;
  estimate->confidence = YawConfidence(estimate->best.value, second, estimate->mean);
}

}  // namespace

double YawDifferenceRad(double a, double b) {
  const double d = Wrap(a - b);
  return std::min(d, kTwoPi - d);
}

double MirrorYawRad(double yaw_rad, double axis_rad) { return Wrap(2 * axis_rad - yaw_rad); }

bool IsMirrorConfusion(double estimate_rad, double truth_rad, double axis_rad,
                       double tolerance_rad) {
  return YawDifferenceRad(estimate_rad, truth_rad) > tolerance_rad &&
         YawDifferenceRad(estimate_rad, MirrorYawRad(truth_rad, axis_rad)) <= tolerance_rad;
}

double YawConfidence(double max, double second, double mean) {
  if (!(max > mean)) return std::numeric_limits<double>::quiet_NaN();
  if (!(second > mean)) return std::numeric_limits<double>::infinity();
  return (max - mean) / (second - mean);
}

std::vector<double> YawLikelihood(const std::vector<double>& match,
                                  const std::vector<double>& yaw_rad, double sigma_rad,
                                  double step_rad) {
  CheckInputs(match, yaw_rad);
  if (!(sigma_rad > 0) || !(step_rad > 0))
    throw std::invalid_argument("YawLikelihood: sigma and step must be > 0");
  const int64_t n = std::max<int64_t>(1, std::llround(kTwoPi / step_rad));
  const double step = kTwoPi / static_cast<double>(n);
  std::vector<double> p(static_cast<size_t>(n), 0.0);
  const double reach = kKernelReach * sigma_rad;
  const double inverse_two_var = 1.0 / (2 * sigma_rad * sigma_rad);
  for (size_t i = 0; i < match.size(); ++i) {
    if (match[i] == 0) continue;
    const double alpha = Wrap(yaw_rad[i]);
    // Every grid angle beta_j = j step (j any integer) within the reach: a reach past pi
    // visits a grid point once per turn, which is the wrapped Gaussian's sum over turns.
    const int64_t first = static_cast<int64_t>(std::ceil((alpha - reach) / step));
    const int64_t last = static_cast<int64_t>(std::floor((alpha + reach) / step));
    for (int64_t j = first; j <= last; ++j) {
      const double d = static_cast<double>(j) * step - alpha;
      p[static_cast<size_t>(((j % n) + n) % n)] += match[i] * std::exp(-d * d * inverse_two_var);
    }
  }
  return p;
}

YawEstimate EstimateYaw(const std::vector<double>& match, const std::vector<double>& yaw_rad,
                        const YawVoteOptions& options) {
  options.Check();
  CheckInputs(match, yaw_rad);
  const double separation = DegToRad(options.min_mode_separation_deg);
  YawEstimate estimate;
  if (options.sigma_deg == 0) {
    // Winner-takes-all: the first of the largest mu_i; modes among the training yaws in
    // circular order.
    const size_t winner =
        static_cast<size_t>(std::max_element(match.begin(), match.end()) - match.begin());
    estimate.best = {Wrap(yaw_rad[winner]), match[winner]};
    estimate.mean = std::accumulate(match.begin(), match.end(), 0.0) / match.size();
    std::vector<size_t> order(match.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return Wrap(yaw_rad[a]) < Wrap(yaw_rad[b]); });
    std::vector<double> sorted(match.size());
    for (size_t j = 0; j < order.size(); ++j) sorted[j] = match[order[j]];
    const size_t winner_position =
        static_cast<size_t>(std::find(order.begin(), order.end(), winner) - order.begin());
    PickSecondMode(
        sorted, CircularModes(sorted, options.min_mode_prominence),
        [&](size_t j) { return Wrap(yaw_rad[order[j]]); }, winner_position, separation, &estimate);
    return estimate;
  }
  const std::vector<double> p =
      YawLikelihood(match, yaw_rad, DegToRad(options.sigma_deg), DegToRad(options.grid_deg));
  const size_t n = p.size();
  const double step = kTwoPi / static_cast<double>(n);
  estimate.mean = std::accumulate(p.begin(), p.end(), 0.0) / static_cast<double>(n);
  const size_t best = static_cast<size_t>(std::max_element(p.begin(), p.end()) - p.begin());
  estimate.best = {static_cast<double>(best) * step, p[best]};
  PickSecondMode(
      p, CircularModes(p, options.min_mode_prominence),
      [&](size_t j) { return static_cast<double>(j) * step; }, best, separation, &estimate);
  // Sub-grid peak: the vertex of the parabola through the peak and its two neighbours.
  const double before = p[(best + n - 1) % n], here = p[best], after = p[(best + 1) % n];
  const double curvature = before - 2 * here + after;
  if (n >= 3 && curvature < 0) {
    const double offset = std::clamp(0.5 * (before - after) / curvature, -0.5, 0.5);
    estimate.best.yaw_rad = Wrap((static_cast<double>(best) + offset) * step);
  }
  return estimate;
}

}  // namespace evalrun
