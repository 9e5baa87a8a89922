#include "metrics/aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "util/error.h"

namespace evalrun {
namespace {

double Rate(size_t count, size_t total) {
  return total == 0 ? std::numeric_limits<double>::quiet_NaN()
                    : static_cast<double>(count) / static_cast<double>(total);
}

void AddIfMeasured(double value, std::vector<double>* values) {
  if (!std::isnan(value)) values->push_back(value);
}

}  // namespace

double PercentileOfSorted(const std::vector<double>& sorted, double percent) {
  EVALRUN_CHECK(percent >= 0 && percent <= 100, "a percentile is in [0, 100]");
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double position = percent / 100.0 * static_cast<double>(sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  if (below + 1 >= sorted.size()) return sorted.back();
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[below + 1] - sorted[below]);
}

ErrorStats Summarize(std::vector<double> values) {
  ErrorStats stats;
  stats.count = values.size();
  if (values.empty()) return stats;
  for (double v : values) EVALRUN_CHECK(!std::isnan(v), "Summarize got a NaN value");
  std::sort(values.begin(), values.end());
  double sum = 0, sum_sq = 0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  const double n = static_cast<double>(values.size());
  const size_t half = values.size() / 2;
  stats.mean = sum / n;
  stats.median = values.size() % 2 ? values[half] : 0.5 * (values[half - 1] + values[half]);
  stats.rmse = std::sqrt(sum_sq / n);
  stats.p95 = PercentileOfSorted(values, 95);
  stats.max = values.back();
  return stats;
}

RowSummary AggregateTrials(const std::vector<TrialScore>& trials, int max_k) {
  EVALRUN_CHECK(max_k >= 1, "AggregateTrials needs max_k >= 1");
  RowSummary row;
  row.n_trials = trials.size();
  std::vector<size_t> in_top_k(static_cast<size_t>(max_k), 0);
  std::vector<double> rot, trans, yaw, add, adds, add_or_adds, bop_mssd, bop_mspd;
  // BOP's ground-truth instances: the trials whose truth is an object, with a true pose. A
  // wrong object's pose is measured (in the true object's frame) but no estimate of the
  // instance; that it was measured at all tells the truth had a pose.
  size_t instances = 0;
  bool mssd_measured = false, mspd_measured = false;
  for (const TrialScore& trial : trials) {
    instances += trial.instance;
    if (trial.failed) {
      ++row.n_failed;
      continue;
    }
    if (trial.correct) ++row.n_correct;
    if (trial.pose_ok) ++row.n_pose_ok;
    if (trial.rank >= 1)
      for (int k = trial.rank; k <= max_k; ++k) ++in_top_k[static_cast<size_t>(k - 1)];
    if (trial.errors) {
      mssd_measured = mssd_measured || !std::isnan(trial.errors->bop_mssd);
      mspd_measured = mspd_measured || !std::isnan(trial.errors->bop_mspd);
    }
    if (!trial.correct || !trial.errors) continue;
    ++row.n_pose_scored;
    AddIfMeasured(trial.errors->rot_err_deg, &rot);
    AddIfMeasured(trial.errors->trans_err_mm, &trans);
    AddIfMeasured(trial.errors->yaw_err_deg, &yaw);
    AddIfMeasured(trial.errors->add_mm, &add);
    AddIfMeasured(trial.errors->adds_mm, &adds);
    AddIfMeasured(trial.errors->add_or_adds_mm, &add_or_adds);
    bop_mssd.push_back(trial.errors->bop_mssd);
    bop_mspd.push_back(trial.errors->bop_mspd);
  }
  row.bop_ar_mssd = mssd_measured ? BopAverageRecall(bop_mssd, instances, BopMssdThresholds())
                                  : std::numeric_limits<double>::quiet_NaN();
  row.bop_ar_mspd = mspd_measured ? BopAverageRecall(bop_mspd, instances, BopMspdThresholds())
                                  : std::numeric_limits<double>::quiet_NaN();
  row.recognition_rate = Rate(row.n_correct, row.n_trials);
  row.pose_success_rate = Rate(row.n_pose_ok, row.n_trials);
  row.pose_success_rate_of_correct = Rate(row.n_pose_ok, row.n_correct);
  for (size_t count : in_top_k) row.top_k_rates.push_back(Rate(count, row.n_trials));
  row.n_top_k = in_top_k;
  for (std::vector<double>* values : {&rot, &trans, &yaw, &add, &adds})
    std::sort(values->begin(), values->end());
  row.rot_err_deg = Summarize(rot);
  row.trans_err_mm = Summarize(trans);
  row.yaw_err_deg = Summarize(yaw);
  row.add_mm = Summarize(add);
  row.adds_mm = Summarize(adds);
  row.add_or_adds_mm = Summarize(std::move(add_or_adds));
  row.values = {std::move(rot), std::move(trans), std::move(yaw), std::move(add), std::move(adds)};
  return row;
}

const std::vector<double>& BopMssdThresholds() {
  static const std::vector<double>* thresholds = [] {
    auto* values = new std::vector<double>;
    for (int i = 0; i < 10; ++i) values->push_back(0.05 + i * 0.05);
    return values;
  }();
  return *thresholds;
}

const std::vector<double>& BopMspdThresholds() {
  static const std::vector<double>* thresholds =
      new std::vector<double>{5, 10, 15, 20, 25, 30, 35, 40, 45, 50};
  return *thresholds;
}

double BopAverageRecall(const std::vector<double>& errors, size_t targets,
                        const std::vector<double>& thresholds) {
  const bool measured =
      std::any_of(errors.begin(), errors.end(), [](double e) { return !std::isnan(e); });
  if (targets == 0 || thresholds.empty() || (!errors.empty() && !measured))
    return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (double threshold : thresholds) {
    size_t correct = 0;
    for (double e : errors) correct += e < threshold;  // NaN is never below
    sum += static_cast<double>(correct) / static_cast<double>(targets);
  }
  return sum / static_cast<double>(thresholds.size());
}

}  // namespace evalrun
