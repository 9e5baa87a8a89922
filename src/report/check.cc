#include "report/check.h"

#include <cmath>

#include <fmt/format.h>

#include "config/document.h"
#include "report/summary_tables.h"
#include "report/table.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

using nlohmann::json;

// Rates are stored rounded from trial counts; without a margin 0.85 - 0.83 (0.0200000…02) would
// fail a 0.02 tolerance it meets.
constexpr double kSlack = 1e-9;

std::string RowName(const json& row) {
  return fmt::format("descriptor {} condition {}", row.at("descriptor").dump(),
                     row.at("condition").dump());
}

// The rate as stored: NaN for null; a missing key or another type is a malformed summary.
double Rate(const json& row, const std::string& metric, const std::string& source, size_t index) {
  const auto it = row.find(metric);
  if (it == row.end() || !(it->is_null() || it->is_number()))
    throw InputError(fmt::format("{}: rows[{}].{}: expected a number or null, found {}", source,
                                 index, metric, it == row.end() ? "none" : it->dump()));
  return it->is_null() ? std::nan("") : it->get<double>();
}

std::string Percent(double rate) {
  return std::isnan(rate) ? "–" : fmt::format("{:.1f}%", 100 * rate);
}

}  // namespace

CheckResult CheckAgainstBaseline(const json& current, const json& baseline,
                                 const std::string& baseline_path, const CheckOptions& options) {
  if (!std::isfinite(options.tolerance) || options.tolerance < 0)
    throw InputError(
        fmt::format("tolerance: expected a non-negative number, found {}", options.tolerance));
  CheckSummaryShape(baseline, baseline_path);
  CheckSummaryShape(current, "summary of the run");
  const json& base_rows = baseline.at("rows");
  const json& run_rows = current.at("rows");
  const std::vector<std::string> axis_order = SweepKeys(baseline);

  // Pair rows first, so a mismatch is reported before any numbers are.
  std::vector<size_t> partner(base_rows.size());
  std::vector<long> matched_by(run_rows.size(), -1);
  for (size_t i = 0; i < base_rows.size(); ++i) {
    const json& row = base_rows[i];
    size_t j = 0;
    // Linear search with json ==: numbers compare by value (2 == 2.0), which a keyed map of
    // dumped conditions would not give; summaries hold hundreds of rows, not millions.
    while (j < run_rows.size() && !(run_rows[j]["descriptor"] == row["descriptor"] &&
                                    run_rows[j]["condition"] == row["condition"]))
      ++j;
    if (j == run_rows.size())
      throw InputError(fmt::format("{}: rows[{}]: expected a row for {} in the run, found none",
                                   baseline_path, i, RowName(row)));
    if (matched_by[j] >= 0)
      throw InputError(
          fmt::format("{}: rows[{}]: expected one row per descriptor and condition, "
                      "found a second for {} (first at rows[{}])",
                      baseline_path, i, RowName(row), matched_by[j]));
    partner[i] = j;
    matched_by[j] = static_cast<long>(i);
  }
  for (size_t j = 0; j < run_rows.size(); ++j)
    if (matched_by[j] < 0)
      throw InputError(
          fmt::format("{}: rows: expected a row for {} (rows[{}] of the run), found none",
                      baseline_path, RowName(run_rows[j]), j));

  CheckResult result;
  for (size_t i = 0; i < base_rows.size(); ++i) {
    const json& base = base_rows[i];
    const json& run = run_rows[partner[i]];
    for (const std::string metric : {"recognition_rate", "pose_success_rate"}) {
      const double before = Rate(base, metric, baseline_path, i);
      const double now = Rate(run, metric, "summary of the run", partner[i]);
      if (std::isnan(before)) continue;  // nothing was scored then: nothing to hold the run to
      ++result.compared;
      Regression change{base["descriptor"].get<std::string>(),
                        ConditionLabel(base["condition"], axis_order), metric, before, now};
      if (std::isnan(now) || before - now > options.tolerance + kSlack)
        result.regressions.push_back(std::move(change));
      else if (now - before > options.tolerance + kSlack)
        result.improvements.push_back(std::move(change));
    }
  }

  if (!result.regressions.empty()) {
    Table table;
    table.header = {"descriptor", "condition", "metric", "baseline", "current", "change"};
    table.right_align = {false, false, false, true, true, true};
    for (const Regression& r : result.regressions)
      table.AddRow({r.descriptor, r.condition, r.metric, Percent(r.baseline), Percent(r.current),
                    std::isnan(r.current)
                        ? std::string("no scored trials")
                        : fmt::format("{:+.1f} pp", 100 * (r.current - r.baseline))});
    result.table = ToMarkdown(table);
  }
  return result;
}

json LoadSummary(const std::string& path) {
  json summary = ParseJson(ReadFile(path), path);
  CheckSummaryShape(summary, path);
  return summary;
}

}  // namespace evalrun
