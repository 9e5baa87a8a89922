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
// the value. Markdown bolds every change beyond `highlight` (in the metric's shown unit: points
// for rates) in either direction. CSV: descriptor, condition, before, after, delta, raw numbers.
std::string CompareTable(const nlohmann::json& before, const nlohmann::json& after,
                         TableFormat format, const std::string& metric = "recognition_rate",
                         double highlight = 2.0);

}  // namespace evalrun
