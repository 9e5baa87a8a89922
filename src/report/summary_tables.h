#pragma once

// Paper-style tables from a run's summary.json: descriptors as rows, test conditions as columns,
// the best value of each column in bold. Also the small helpers plots.h and check.h share: which
// conditions a summary has, what a condition is called, where a metric lives in a row.

#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "report/table.h"

namespace evalrun {

// "md" (or "markdown"), "latex" (or "tex"), "csv", "html" (a fragment: tables, headings and
// notes, as the HTML report holds them); anything else is an InputError listing them.
TableFormat ParseTableFormat(std::string_view text);

// How a cell shows the interval of its value (summary.json's *_ci): "83.3 ±9.3" (the larger
// distance from the value to a bound: Wilson intervals are not symmetric), "83.3 [74.0, 90.0]",
// or the value alone. Cells without an interval show the value alone in every style.
enum class IntervalStyle { kPlusMinus, kBounds, kNone };

// "pm", "bounds", "none"; anything else is an InputError listing them.
IntervalStyle ParseIntervalStyle(std::string_view text);

// How a metric's table is laid out. Columns: descriptors as rows, every condition a column.
// Grid: one table per descriptor, one sweep axis as rows (the object axis of `report
// --by-object`, else the first), the other axes' combinations as columns, which reads better
// than 21 columns for a 7 x 3 sweep. Auto: grid with two or more axes, else columns. CSV is
// always columns (one line per descriptor, machine-readable).
enum class TableLayout { kAuto, kColumns, kGrid };

// "auto", "columns", "grid"; anything else is an InputError listing them.
TableLayout ParseTableLayout(std::string_view text);

struct TableOptions {
  IntervalStyle intervals = IntervalStyle::kPlusMinus;
  TableLayout layout = TableLayout::kAuto;
};

// One metric of a summary row, resolved: where it is and how to show it.
struct MetricInfo {
  std::string name;               // canonical: "recognition_rate", "rot_err_deg.median"
  std::vector<std::string> path;  // keys inside a row: {"rot_err_deg", "median"}
  std::string title;              // "median rotation error (deg)"
  bool is_rate = false;           // stored as a fraction in [0, 1], shown in percent
  bool higher_is_better = false;  // rates: higher; errors and times: lower
  int decimals = 1;               // shown with this many decimals (in percent for rates)
  // Rates that summary.json's "pairwise" tests (recognition_rate, pose_success_rate): their
  // tables mark the best row by significance, not by value alone.
  bool paired = false;
};

// recognition_rate, pose_success_rate, rot_err_deg[.mean|.median|.rmse],
// trans_err_mm[.mean|.median|.rmse], add_mm[.mean|.median],
// time_ms.{feature|match|pose|render}[.mean|.median|.p95]; the statistic defaults to the median.
// An unknown metric is an InputError listing the supported ones.
MetricInfo ParseMetric(const std::string& metric);

// The metric's value in a summary row; NaN when it is null (no scored trials) or absent.
// A value of another type is an InputError.
double MetricValue(const nlohmann::json& row, const MetricInfo& metric);

// The metric's interval in a summary row, at its path with "_ci" after the last key
// ({"rot_err_deg", "median_ci"}; rmse and p95 have none): NaN bounds when it is null or
// absent; anything but [number, number] is an InputError.
std::pair<double, double> MetricInterval(const nlohmann::json& row, const MetricInfo& metric);

// The number at `path` inside `node` (a summary row: {"time_ms", "feature", "median"}), NaN
// when a step is missing or not an object or the value is not a number; NumberOr gives
// `fallback` instead. For the optional numbers of a summary another program may have written.
double NumberAt(const nlohmann::json& node, std::initializer_list<const char*> path);
double NumberOr(const nlohmann::json& object, const char* key, double fallback);

// The summary's statistics.confidence, or 0.95 when it has none or one outside [0.5, 0.999].
double SummaryConfidence(const nlohmann::json& summary);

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

// The summary's sweep axis with this key ({"key", "values", ...}), or null.
const nlohmann::json* FindSweepAxis(const nlohmann::json& summary, const std::string& key);

// One metric as a table: descriptors as rows in SummaryDescriptors order, SummaryColumns as
// columns. Markdown and LaTeX show rates in percent with 1 decimal, errors (deg, mm) with 1 and
// times (ms) with 2, each with its interval in `options.intervals` style, a missing row or NaN
// as "–" (Markdown) / "--" (LaTeX), and the best value of each column in bold (ties all bold,
// compared as shown; no bold with a single descriptor). A paired rate whose column has
// "pairwise" tests instead bolds the best row and every row not significantly worse than it
// (Holm-adjusted McNemar p >= 1 - statistics.confidence): ties shown as ties; a best row
// significantly better than every other carries a dagger, and a footnote under the table gives
// its p-value against the runner-up. LaTeX is a booktabs tabular preceded by a comment naming
// experiment and metric. CSV holds the raw stored numbers (fractions for rates), unbolded,
// empty for NaN.
std::string SummaryTable(const nlohmann::json& summary, TableFormat format,
                         const std::string& metric = "recognition_rate",
                         const TableOptions& options = {});

// The whole summary.md / summary.tex: a title, one table per metric (recognition rate, pose
// success rate, median rotation error, median translation error, median feature time), then a
// training and timing table with one row per descriptor: trials and failed trials summed over
// conditions, training views and seconds (from the first condition that has them: training is
// shared by all test conditions), and the median over conditions of each condition's median
// feature / match / pose time. For kCsv it is instead one long-form CSV, a line per
// (descriptor, condition) with every statistic and the bounds (_low, _high) of the headline
// ones' intervals, which spreadsheets and pandas read directly.
std::string SummaryReport(const nlohmann::json& summary, TableFormat format,
                          const TableOptions& options = {});

// summary.json's "pairwise" as tables, one per condition and rate: the rows' descriptors on
// both axes, each cell the Holm-adjusted McNemar p-value of the pair (bold below the
// significance level) with the discordant counts "p (a:b)"; CSV is one long form: condition
// columns, metric, first, second, n, first_only, second_only, p, p_holm. For `evalrun report
// --pairwise`; a summary without "pairwise" (one descriptor) gives a one-line note.
std::string PairwiseTables(const nlohmann::json& summary, TableFormat format);

// MakeConfusion's matrices as tables, one per pipeline and condition under a heading naming
// both: true objects as rows, predicted objects (then "none": no standing prediction) as
// columns, counts; the diagonal (right answers) bold in Markdown and LaTeX. CSV is one long
// form instead: descriptor, the sweep's columns, true, predicted, count (non-zero cells).
std::string ConfusionTables(const nlohmann::json& confusion, TableFormat format);

}  // namespace evalrun
