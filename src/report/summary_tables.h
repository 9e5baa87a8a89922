#pragma once

// Paper-style tables from a run's summary.json: descriptors as rows, test conditions as columns,
// the best value of each column in bold. Also the small helpers plots.h and check.h share: which
// conditions a summary has, what a condition is called, where a metric lives in a row.

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace evalrun {

enum class TableFormat { kMarkdown, kLatex, kCsv };

// "md" (or "markdown"), "latex" (or "tex"), "csv"; anything else is an InputError listing them.
TableFormat ParseTableFormat(std::string_view text);

// One metric of a summary row, resolved: where it is and how to show it.
struct MetricInfo {
  std::string name;               // canonical: "recognition_rate", "rot_err_deg.median"
  std::vector<std::string> path;  // keys inside a row: {"rot_err_deg", "median"}
  std::string title;              // "median rotation error (deg)"
  bool is_rate = false;           // stored as a fraction in [0, 1], shown in percent
  bool higher_is_better = false;  // rates: higher; errors and times: lower
  int decimals = 1;               // shown with this many decimals (in percent for rates)
};

// recognition_rate, pose_success_rate, rot_err_deg[.mean|.median|.rmse],
// trans_err_mm[.mean|.median|.rmse], add_mm[.mean|.median],
// time_ms.{feature|match|pose|render}[.mean|.median|.p95]; the statistic defaults to the median.
// An unknown metric is an InputError listing the supported ones.
MetricInfo ParseMetric(const std::string& metric);

// The metric's value in a summary row; NaN when it is null (no scored trials) or absent.
// A value of another type is an InputError.
double MetricValue(const nlohmann::json& row, const MetricInfo& metric);

// Throws InputError "SOURCE: rows[3].descriptor: expected a string, found 42" unless `summary`
// is an object with a "rows" array of objects that each have a string "descriptor" and an
// object "condition"; "sweep" (array of {"key", non-empty "values"}) and "descriptors" (array of
// strings) are optional but checked when present.
void CheckSummaryShape(const nlohmann::json& summary, const std::string& source);

// A table column: one test condition (an object of sweep-axis values) and its header text.
struct SummaryColumn {
  nlohmann::json condition;
  std::string label;  // "sigma_mm=2", "sigma_mm=2, fraction=0.5", or "all" without a sweep
};

// The summary's conditions in grid order (first "sweep" axis slowest, last fastest). Without a
// "sweep" the distinct row conditions in order of first appearance; an empty sweep gives one
// condition {} labelled "all".
std::vector<SummaryColumn> SummaryColumns(const nlohmann::json& summary);

// The summary's "descriptors" in order, then any descriptor that only appears in its rows.
std::vector<std::string> SummaryDescriptors(const nlohmann::json& summary);

// A summary's rows by descriptor and condition, indexed once: a table looks up every cell,
// and a scan per cell would be quadratic in the conditions. Conditions compare as JSON (its
// ordering, like its ==, compares numbers by value: 2 finds 2.0).
class SummaryRows {
 public:
  explicit SummaryRows(const nlohmann::json& summary);
  // The first row with this descriptor and condition, or nullptr.
  const nlohmann::json* Find(const std::string& descriptor, const nlohmann::json& condition) const;

 private:
  std::map<std::pair<std::string, nlohmann::json>, const nlohmann::json*> rows_;
};

// Short axis names: each key's last path component ("perturb.depth_noise.sigma_mm" →
// "sigma_mm"), or the full key where two keys would share a short name.
std::vector<std::string> AxisNames(const std::vector<std::string>& keys);

// "sigma_mm=2, fraction=0.5" ("all" for {}): keys in `axis_order` first, in that order, then
// any others alphabetically. Numbers print shortest ("2", "0.25"), strings unquoted.
std::string ConditionLabel(const nlohmann::json& condition,
                           const std::vector<std::string>& axis_order = {});

// The summary's sweep-axis keys in order (empty without a sweep).
std::vector<std::string> SweepKeys(const nlohmann::json& summary);

// One metric as a table: descriptors as rows in SummaryDescriptors order, SummaryColumns as
// columns. Markdown and LaTeX show rates in percent with 1 decimal, errors (deg, mm) with 1 and
// times (ms) with 2, a missing row or NaN as "–" (Markdown) / "--" (LaTeX), and the best value
// of each column in bold (ties all bold, compared as shown; no bold with a single descriptor).
// LaTeX is a booktabs tabular preceded by a comment naming experiment and metric. CSV holds the
// raw stored numbers (fractions for rates), unbolded, empty for NaN.
std::string SummaryTable(const nlohmann::json& summary, TableFormat format,
                         const std::string& metric = "recognition_rate");

// The whole summary.md / summary.tex: a title, one table per metric (recognition rate, pose
// success rate, median rotation error, median translation error, median feature time), then a
// training and timing table with one row per descriptor: trials and failed trials summed over
// conditions, training views and seconds (from the first condition that has them: training is
// shared by all test conditions), and the median over conditions of each condition's median
// feature / match / pose time. For kCsv it is instead one long-form CSV, a line per
// (descriptor, condition) with every statistic, which spreadsheets and pandas read directly.
std::string SummaryReport(const nlohmann::json& summary, TableFormat format);

// MakeConfusion's matrices as tables, one per pipeline and condition under a heading naming
// both: true objects as rows, predicted objects (then "none": no standing prediction) as
// columns, counts; the diagonal (right answers) bold in Markdown and LaTeX. CSV is one long
// form instead: descriptor, the sweep's columns, true, predicted, count (non-zero cells).
std::string ConfusionTables(const nlohmann::json& confusion, TableFormat format);

}  // namespace evalrun
