#pragma once

// CI regression check: a run's summary.json against a committed baseline summary.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace evalrun {

struct CheckOptions {
  double tolerance = 0.02;  // largest allowed drop of a rate, as a fraction (0.02 = 2 points)
};

// One rate of one (descriptor, condition) that moved by more than the tolerance.
struct Regression {
  std::string descriptor, condition /* "sigma_mm=2" or "all" */, metric;
  double baseline, current;  // fractions; current is NaN when the run scored no trials
};

struct CheckResult {
  std::vector<Regression> regressions;
  std::string table;  // markdown-ish text table of regressions, empty if none
  // Informational, never a failure: rates that rose by more than the tolerance (a hint that the
  // baseline may be refreshed), and how many (row, metric) pairs were compared.
  std::vector<Regression> improvements;
  size_t compared = 0;
};

// Compares recognition_rate and pose_success_rate of every baseline row with the run's row of
// the same descriptor and condition (conditions compared as JSON objects, numbers by value so 2
// matches 2.0). A rate fell when baseline - current > tolerance, or when the run has NaN (null)
// where the baseline has a number; a null baseline value is not compared. Throws InputError
// naming `baseline_path` when the baseline is malformed or the rows do not correspond one to
// one, e.g. `x.json: rows[3]: expected a row for descriptor "esf" condition {"sigma_mm":2} in
// the run, found none`, and when the tolerance is negative or not finite.
CheckResult CheckAgainstBaseline(const nlohmann::json& current, const nlohmann::json& baseline,
                                 const std::string& baseline_path, const CheckOptions& options);

// Reads and parses a summary.json; InputError naming the file on a missing file, bad JSON or a
// shape CheckSummaryShape rejects (no "rows" array, a row without descriptor or condition …).
nlohmann::json LoadSummary(const std::string& path);

}  // namespace evalrun
