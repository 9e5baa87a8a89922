#pragma once

// CI regression check: a run's summary.json against a committed baseline summary.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stats/intervals.h"

namespace evalrun {

struct CheckOptions {
  double tolerance = 0.02;  // largest allowed drop of a rate, as a fraction (0.02 = 2 points)
};

// One rate of one (descriptor, condition), in the baseline and in the run, and whether the
// change is noise-sized: its interval and, when both rows carry the trials' outcomes on the
// same test cases, McNemar's exact p.
struct RateChange {
  std::string descriptor, condition /* "sigma_mm=2" or "all" */, metric;
  double baseline = 0, current = 0;  // fractions; current is NaN when the run scored none
  // current - baseline at the run's confidence (statistics.confidence): Newcombe's paired
  // interval when paired, else his interval for independent rates from n_trials and the
  // counts; NaN bounds when the rows lack the counts.
  Interval change;
  bool paired = false;
  double p = std::numeric_limits<double>::quiet_NaN();  // exact McNemar, when paired
};

struct CheckResult {
  std::vector<RateChange> regressions;  // fell by more than the tolerance
  std::string table;                    // markdown-ish text table of regressions, empty if none
  // Informational, never a failure: rates that rose by more than the tolerance (a hint that the
  // baseline may be refreshed), and how many (row, metric) pairs were compared.
  std::vector<RateChange> improvements;
  size_t compared = 0;
  std::vector<RateChange> rates;  // every compared rate, in baseline order
  double confidence = 0.95;       // of the intervals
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

// The comparison for other CI systems: JUnit XML (a <testsuite> with one <testcase> per row
// and rate, a <failure> for each regression, GitLab, Jenkins and GitHub read it) and a short
// Markdown summary (verdict, then the regressions and improvements with their intervals).
std::string CheckJUnitXml(const CheckResult& result, const std::string& experiment,
                          const std::string& baseline_path, double tolerance);
std::string CheckMarkdown(const CheckResult& result, const std::string& baseline_path,
                          double tolerance);

// Reads and parses a summary.json; InputError naming the file on a missing file, bad JSON or a
// shape CheckSummaryShape rejects (no "rows" array, a row without descriptor or condition …).
nlohmann::json LoadSummary(const std::string& path);

}  // namespace evalrun
