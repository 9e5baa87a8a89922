#pragma once

// Yaw (rotation about the vertical axis) from appearance matches, after Ekvall, Hoffmann and
// Kragic 2003, sec. IV-B: the i-th of N training images shows the object at a known yaw
// alpha_i and matches the query to degree mu_i (a CCH intersection, say); the yaw likelihood is
// the match values convolved with a Gaussian kernel,
//   P(beta) = sum_i mu_i G(beta - alpha_i; sigma)          (eq. 2-3)
// with beta - alpha_i wrapped around the circle (a wrapped Gaussian: every turn counts), and
// the estimate is argmax P. sigma = 0 is the paper's winner-takes-all baseline: the alpha_i of
// the largest mu_i. The confidence is the paper's eq. (4) between the two largest modes,
//   C = (mu_max - mu_avg) / (mu_2nd - mu_avg),
// on P (mu_avg its mean over the circle) or, for sigma = 0, on the mu_i themselves; a large C
// is an unambiguous estimate, C near 1 two equally good yaws (often mirror poses +-X, sec. IV-B
// and V, which is why the second mode is reported).
//
// Angles are radians inside, degrees in the options (as everywhere in evalrun).

#include <limits>
#include <optional>
#include <vector>

#include "config/check.h"

namespace evalrun {

struct YawVoteOptions {
  // The paper cross-validated sigma = 2 for its rice packet without a unit: read as training
  // images (70 over the circle, 5.1 degrees apart) it is about 10 degrees; as degrees it would
  // barely reach the neighbours. On noisy synthetic match curves (yaw_vote_test) the mean error
  // was 3.8 / 3.7 / 2.3 / 1.0 degrees for sigma 0 / 2 / 5 / 10. 0 = winner-takes-all.
  double sigma_deg = 10.0;
  // P is evaluated on this grid over [0, 360), then the peak is refined by a parabola through
  // its grid neighbours.
  double grid_deg = 0.25;
  // Two modes closer than this are one mode with ripples: the second mode is the largest
  // local maximum at least this far from the estimate.
  double min_mode_separation_deg = 20.0;
  // A local maximum is a mode only when it stands out of its surroundings (its topographic
  // prominence: its value minus the higher of the lowest points on the way to a higher value
  // either side) by this fraction of P's range; kernel ripples over a flat base are not modes.
  double min_mode_prominence = 0.05;

  template <class V>
  void VisitFields(V& v) {
    v("sigma_deg", sigma_deg,
      "Gaussian kernel sigma over the training yaws, degrees; 0 = winner-takes-all (the "
      "paper's baseline)");
    v("grid_deg", grid_deg, "step of the grid P(beta) is evaluated on, degrees");
    v("min_mode_separation_deg", min_mode_separation_deg,
      "the second mode is the best local maximum at least this far from the estimate, degrees");
    v("min_mode_prominence", min_mode_prominence,
      "a mode's prominence must be at least this fraction of max P - min P");
  }
  void Check() const {
    CheckRange("sigma_deg", sigma_deg, 0, 180);
    CheckRange("grid_deg", grid_deg, 0.001, 10);
    CheckRange("min_mode_separation_deg", min_mode_separation_deg, 0, 180);
    CheckRange("min_mode_prominence", min_mode_prominence, 0, 1);
  }
};

struct YawMode {
  double yaw_rad = 0;  // in [0, 2 pi)
  double value = 0;    // P (or mu for sigma = 0) there
};

struct YawEstimate {
  YawMode best;                   // the estimate, argmax P
  std::optional<YawMode> second;  // the second-largest mode; none when P has one mode
  double mean = 0;                // mu_avg
  // C of eq. (4), >= 1 (higher is more confident): +inf without a second mode or when the
  // second mode is not above the mean; NaN when P is flat (every mu equal: no estimate).
  double confidence = std::numeric_limits<double>::quiet_NaN();
};

// The estimate from match values `match` (mu_i >= 0) of training images at yaws `yaw_rad`
// (alpha_i, any real; wrapped). Throws std::invalid_argument on empty or different-sized
// inputs, a negative or non-finite mu or a non-finite alpha; OptionError on bad options.
YawEstimate EstimateYaw(const std::vector<double>& match, const std::vector<double>& yaw_rad,
                        const YawVoteOptions& options = {});

// P(beta_j) on the grid beta_j = j * step_rad, j < round(2 pi / step_rad), sigma_rad > 0.
std::vector<double> YawLikelihood(const std::vector<double>& match,
                                  const std::vector<double>& yaw_rad, double sigma_rad,
                                  double step_rad);

// Eq. (4): (max - mean) / (second - mean); +inf when second <= mean < max, NaN when max <= mean.
double YawConfidence(double max, double second, double mean);

// |a - b| wrapped to [0, pi] (the yaw error, radians).
double YawDifferenceRad(double a, double b);

// The mirror pose of `yaw_rad` about the yaw `axis_rad` (the paper's +-X confusion: an object
// turned X one way looks like the one turned X the other way from the same front), in [0, 2 pi).
double MirrorYawRad(double yaw_rad, double axis_rad = 0);

// True when `estimate_rad` is within `tolerance_rad` of the mirror of `truth_rad` about
// `axis_rad` and not within it of the truth itself: a mirror-pose confusion.
bool IsMirrorConfusion(double estimate_rad, double truth_rad, double axis_rad,
                       double tolerance_rad);

}  // namespace evalrun
