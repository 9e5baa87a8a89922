#pragma once

// `evalrun plan CONFIG`: what a run will cost and which differences it can tell apart, before
// it runs.

#include <cstddef>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "runner/experiment.h"

namespace evalrun {

struct PlanQuestion {
  // A difference of two recognition rates to detect (0.05: 5 points); 0 asks nothing.
  double detect = 0;
  // The rate around which; NaN: the median of the previous run's recognition rates, else 0.8.
  double rate = std::numeric_limits<double>::quiet_NaN();
  double power = 0.8;
  int threads = 1;  // the time estimate's worker count
};

// The run's size (conditions, test cases, rows, trials, training views), an estimate of its
// time from `previous` (an earlier run's summary.json, or null: its mean per-stage times per
// trial and its training seconds), the smallest difference its test cases per condition can
// detect at report.confidence and `question.power` (unpaired, and paired for the share of cases
// two pipelines disagree on), and for `question.detect` the test views per condition that
// difference needs (Fleiss; Connor for McNemar's test). Markdown.
std::string PlanReport(const Experiment& experiment, size_t object_count,
                       const nlohmann::json* previous, const std::string& previous_path,
                       const PlanQuestion& question);

}  // namespace evalrun
