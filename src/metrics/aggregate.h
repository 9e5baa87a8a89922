#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "metrics/score.h"

namespace evalrun {

// Order statistics of a set of values (errors, timings), in the values' unit. Every field is
// a function of the multiset of values alone: the values are sorted before anything is summed,
// so shuffling the trials (threads, shards, resume) cannot change a digit. NaN when count is 0.
struct ErrorStats {
  size_t count = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();  // mean of the middle two if even
  double rmse = std::numeric_limits<double>::quiet_NaN();    // sqrt(mean of squares)
  // Linear interpolation between closest ranks, position 0.95 (n - 1): numpy's default.
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

// Statistics of `values`; a NaN among them is a caller bug (EVALRUN_CHECK): leave unmeasured
// values out instead.
ErrorStats Summarize(std::vector<double> values);

// The linear-interpolation percentile (0..100) of values sorted ascending; NaN when empty.
double PercentileOfSorted(const std::vector<double>& sorted, double percent);

// One row of summary.json: the trials of one descriptor under one condition.
struct RowSummary {
  size_t n_trials = 0;   // all trials, failed ones included
  size_t n_failed = 0;   // produced no prediction
  size_t n_correct = 0;  // top-1 correct
  size_t n_pose_ok = 0;
  // Trials behind the error statistics: not failed, top-1 correct, with a pose. Errors of a
  // wrong object's pose are measured in a different model's frame and mean nothing, so they
  // stay in trials.csv and out of the statistics.
  size_t n_pose_scored = 0;

  // Higher is better. Over all trials, failed ones counting as wrong (a method that gives no
  // answer gets no credit). NaN for an empty row.
  double recognition_rate = std::numeric_limits<double>::quiet_NaN();   // top-1
  double pose_success_rate = std::numeric_limits<double>::quiet_NaN();  // n_pose_ok / n_trials
  double pose_success_rate_of_correct = std::numeric_limits<double>::quiet_NaN();  // / n_correct
  std::vector<double> top_k_rates;  // [k - 1]: the top-k recognition rate, k = 1 .. max_k
  std::vector<size_t> n_top_k;      // [k - 1]: trials with the true object among the top k

  // Lower is better; over the n_pose_scored trials, skipping NaN values (ADD without model
  // points; a degenerate estimated pose, which never counts as pose_ok either).
  ErrorStats rot_err_deg;
  ErrorStats trans_err_mm;
  ErrorStats yaw_err_deg;
  ErrorStats add_mm;
  ErrorStats adds_mm;
  ErrorStats add_or_adds_mm;

  // The BOP Challenge's average recalls of MSSD and MSPD (BopAverageRecall over the trials whose
  // truth is an instance, each one ground-truth instance; a failed trial or a wrong object
  // recalls nothing; a right object's pose that could not be measured neither). Higher is
  // better. NaN when no trial's pose could be measured at all: no true poses (a capture scored
  // for recognition alone), no model points, for MSPD no camera (whole-object observations).
  double bop_ar_mssd = std::numeric_limits<double>::quiet_NaN();
  double bop_ar_mspd = std::numeric_limits<double>::quiet_NaN();

  // The values behind the error statistics, sorted ascending (for their bootstrap intervals).
  struct Values {
    std::vector<double> rot_err_deg, trans_err_mm, yaw_err_deg, add_mm, adds_mm;
  } values;
};

RowSummary AggregateTrials(const std::vector<TrialScore>& trials, int max_k = 1);

// The BOP Challenge's correctness thresholds: MSSD over the diameter 0.05, 0.10, ... 0.50 and
// MSPD 5, 10, ... 50 px at 640 px width (bop_toolkit scripts/eval_bop19_pose.py, as
// np.arange(0.05, 0.51, 0.05) computes them).
const std::vector<double>& BopMssdThresholds();
const std::vector<double>& BopMspdThresholds();

// The BOP average recall of one error (Hodan et al., "BOP Challenge 2020 on 6D Object
// Localization", ECCVW 2020; bop_toolkit eval_bop19_pose.py, eval_calc_scores.py,
// pose_matching.py): the mean over `thresholds` of the recall, the share of the `targets`
// ground-truth instances whose estimate has an error below the threshold (strictly, as
// pose_matching tests it). `errors`: one per instance with an estimate of the right object
// (NaN: not measured, never below a threshold). In [0, 1], higher is better; NaN when targets
// is 0, or when there are errors and every one is NaN.
double BopAverageRecall(const std::vector<double>& errors, size_t targets,
                        const std::vector<double>& thresholds);

}  // namespace evalrun
