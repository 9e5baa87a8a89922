#include "report/check.h"

#include <cmath>

#include <fmt/format.h>

#include "config/document.h"
#include "report/outcomes.h"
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

// How sure the change of one rate is (CompareRates).
void MeasureChange(const json& base, const json& run, const std::string& baseline_path,
                   double confidence, RateChange* change) {
  const RateChangeStats stats = CompareRates(base, run, change->metric == "recognition_rate",
                                             confidence, baseline_path, "summary of the run");
  change->change = stats.change;
  change->paired = stats.paired;
  change->p = stats.p;
}

std::string PointsInterval(const Interval& interval) {
  if (std::isnan(interval.low)) return "–";
  return fmt::format("[{:+.1f}, {:+.1f}] pp", 100 * interval.low, 100 * interval.high);
}

std::string PValue(const RateChange& change) {
  return change.paired ? fmt::format("{:.2g}", change.p) : std::string("unpaired");
}

// The regressions or improvements as a Markdown table.
std::string ChangeTable(const std::vector<RateChange>& changes, double confidence) {
  Table table;
  table.header = {"descriptor",
                  "condition",
                  "metric",
                  "baseline",
                  "current",
                  "change",
                  fmt::format("{:g} % interval", 100 * confidence),
                  "McNemar p"};
  table.right_align = {false, false, false, true, true, true, true, true};
  for (const RateChange& r : changes)
    table.AddRow({r.descriptor, r.condition, r.metric, Percent(r.baseline), Percent(r.current),
                  std::isnan(r.current) ? std::string("no scored trials")
                                        : fmt::format("{:+.1f} pp", 100 * (r.current - r.baseline)),
                  PointsInterval(r.change), PValue(r)});
  return ToMarkdown(table);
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
  result.confidence = SummaryConfidence(current);
  for (size_t i = 0; i < base_rows.size(); ++i) {
    const json& base = base_rows[i];
    const json& run = run_rows[partner[i]];
    for (const std::string metric : {"recognition_rate", "pose_success_rate"}) {
      const double before = Rate(base, metric, baseline_path, i);
      const double now = Rate(run, metric, "summary of the run", partner[i]);
      if (std::isnan(before)) continue;  // nothing was scored then: nothing to hold the run to
      ++result.compared;
      RateChange change;
      change.descriptor = base["descriptor"].get<std::string>();
      change.condition = ConditionLabel(base["condition"], axis_order);
      change.metric = metric;
      change.baseline = before;
      change.current = now;
      MeasureChange(base, run, baseline_path, result.confidence, &change);
      result.rates.push_back(change);
      if (std::isnan(now) || before - now > options.tolerance + kSlack)
        result.regressions.push_back(std::move(change));
      else if (now - before > options.tolerance + kSlack)
        result.improvements.push_back(std::move(change));
    }
  }

  if (!result.regressions.empty())
    result.table = ChangeTable(result.regressions, result.confidence);
  return result;
}

std::string CheckJUnitXml(const CheckResult& result, const std::string& experiment,
                          const std::string& baseline_path, double tolerance) {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += fmt::format(
      "<testsuites><testsuite name=\"evalrun check {}\" tests=\"{}\" failures=\"{}\" "
      "errors=\"0\">\n",
      XmlEscape(experiment), result.rates.size(), result.regressions.size());
  for (const RateChange& rate : result.rates) {
    out += fmt::format("  <testcase classname=\"{}.{}\" name=\"{} {}\">\n", XmlEscape(experiment),
                       XmlEscape(rate.descriptor), XmlEscape(rate.condition), rate.metric);
    const bool fell = std::isnan(rate.current) || rate.baseline - rate.current > tolerance + kSlack;
    const std::string detail = fmt::format(
        "{} {} {}: baseline {}, current {}, change {} (interval {}, McNemar p {})", rate.descriptor,
        rate.condition, rate.metric, Percent(rate.baseline), Percent(rate.current),
        std::isnan(rate.current) ? std::string("none")
                                 : fmt::format("{:+.1f} pp", 100 * (rate.current - rate.baseline)),
        PointsInterval(rate.change), PValue(rate));
    if (fell)
      out += fmt::format(
          "    <failure message=\"fell by more than {:g} pp against {}\">{}</failure>\n",
          100 * tolerance, XmlEscape(baseline_path), XmlEscape(detail));
    else
      out += fmt::format("    <system-out>{}</system-out>\n", XmlEscape(detail));
    out += "  </testcase>\n";
  }
  return out + "</testsuite></testsuites>\n";
}

std::string CheckMarkdown(const CheckResult& result, const std::string& baseline_path,
                          double tolerance) {
  std::string out =
      result.regressions.empty()
          ? fmt::format(
                "### evalrun check passed\n\n{} rates compared with `{}`: none fell by "
                "more than {:g} points.\n",
                result.compared, baseline_path, 100 * tolerance)
          : fmt::format(
                "### evalrun check FAILED\n\n{} of {} rates fell by more than {:g} points "
                "against `{}`.\n",
                result.regressions.size(), result.compared, 100 * tolerance, baseline_path);
  if (!result.regressions.empty())
    out += "\nFell:\n\n" + ChangeTable(result.regressions, result.confidence);
  if (!result.improvements.empty())
    out += "\nRose (the baseline may be refreshed):\n\n" +
           ChangeTable(result.improvements, result.confidence);
  if (!result.regressions.empty() || !result.improvements.empty())
    out += fmt::format(
        "\nThe interval is the change's {:g} % interval; McNemar p tests the same test cases "
        "in both runs (\"unpaired\" when the baseline has no per-trial outcomes). An interval "
        "that holds 0 is a change the test cases cannot tell from noise.\n",
        100 * result.confidence);
  return out;
}

json LoadSummary(const std::string& path) {
  json summary = ParseJson(ReadFile(path), path);
  CheckSummaryShape(summary, path);
  return summary;
}

}  // namespace evalrun
