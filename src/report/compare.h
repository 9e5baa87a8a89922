#pragma once

// Two runs side by side: the same paper-style table as SummaryTable, each cell the second
// run's value with its difference from the first, for `evalrun report A B --compare` and
// scripts/refresh-baselines.

#include <string>

#include <nlohmann/json.hpp>

#include "report/summary_tables.h"

namespace evalrun {

// Descriptors as rows (the first run's order, then any only the second has), conditions as
// columns (likewise). A cell is "after (+delta)": rates in percent and their change in
// percentage points, errors and times in their units; "–" where either run lacks the row or
// the value. Recognition and pose success rates add the change's interval (CompareRates, at
// the second run's statistics.confidence) and, when the runs share test cases, McNemar's p:
// "85.0 (+5.0 [+1.2, +8.9], p 0.016)", bold when the interval leaves out 0. Other metrics are
// bold when the change passes `highlight` (in the metric's shown unit) in either direction.
// CSV: descriptor, condition, before, after, delta, delta_low, delta_high, p, raw numbers.
std::string CompareTable(const nlohmann::json& before, const nlohmann::json& after,
                         TableFormat format, const std::string& metric = "recognition_rate",
                         double highlight = 2.0);

}  // namespace evalrun
