#include "report/summary_tables.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

#include "report/table.h"
#include "util/error.h"

namespace evalrun {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "42", "\"abc\"", "an array": enough of a value to recognise it in a one-line error.
std::string Found(const json& value) {
  if (value.is_array()) return "an array";
  if (value.is_object()) return "an object";
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

[[noreturn]] void Fail(const std::string& source, const std::string& key,
                       const std::string& expected, const std::string& found) {
  throw InputError(source + ": " + (key.empty() ? "" : key + ": ") + "expected " + expected +
                   ", found " + found);
}

std::string ValueText(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_integer()) return value.dump();
  if (value.is_number_float()) return fmt::format("{:g}", value.get<double>());
  return value.dump();  // bools print as true/false
}

// Every combination of the axes' values, last axis fastest.
std::vector<json> Grid(const json& sweep) {
  std::vector<json> conditions = {json::object()};
  for (const json& axis : sweep) {
    std::vector<json> next;
    for (const json& partial : conditions)
      for (const json& value : axis["values"]) {
        json condition = partial;
        condition[axis["key"].get<std::string>()] = value;
        next.push_back(std::move(condition));
      }
    conditions = std::move(next);
  }
  return conditions;
}

// CSV keeps the stored number: shortest text that reads back to the same double.
std::string RawNumber(double value) {
  return std::isnan(value) ? std::string() : fmt::format("{}", value);
}

// Which cells of a column are marked: bold, and the one best row that is significantly better
// than every other (the dagger) with its footnote.
struct ColumnMarks {
  std::vector<bool> bold;
  int dagger = -1;
  std::string note;
};

// The cells' values as shown (rounded to the table's decimals), NaN where there is none: ties
// are decided on these, so two cells that read the same are both bold or neither.
std::vector<double> Shown(const std::vector<double>& values, int decimals, double scale) {
  const double unit = std::pow(10.0, decimals);
  std::vector<double> shown(values.size(), kNaN);
  for (size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) shown[i] = std::round(values[i] * scale * unit);
  return shown;
}

// The index of the best shown value (the first of equals), or -1 when there is none.
int BestIndex(const std::vector<double>& shown, bool higher_is_better) {
  int best = -1;
  for (size_t i = 0; i < shown.size(); ++i) {
    if (std::isnan(shown[i])) continue;
    if (best < 0 || (higher_is_better ? shown[i] > shown[static_cast<size_t>(best)]
                                      : shown[i] < shown[static_cast<size_t>(best)]))
      best = static_cast<int>(i);
  }
  return best;
}

// The best shown value bold, ties all bold.
ColumnMarks BestByValue(const std::vector<double>& shown, bool higher_is_better) {
  ColumnMarks marks;
  marks.bold.assign(shown.size(), false);
  const int best = BestIndex(shown, higher_is_better);
  if (best < 0) return marks;
  for (size_t i = 0; i < shown.size(); ++i)
    marks.bold[i] = shown[i] == shown[static_cast<size_t>(best)];
  return marks;
}

std::string Cell(double value, const std::pair<double, double>& interval, bool bold, bool dagger,
                 int decimals, double scale, IntervalStyle style, TableFormat format) {
  if (!std::isfinite(value)) return Dash(format);
  const auto number = [&](double x) { return fmt::format("{:.{}f}", x * scale + 0.0, decimals); };
  std::string text = number(value);
  if (bold) text = Bold(text, format);
  if (dagger) text += format == TableFormat::kLatex ? "$^\\dagger$" : "†";
  const auto [low, high] = interval;
  if (std::isnan(low) || style == IntervalStyle::kNone) return text;
  const std::string pm = format == TableFormat::kLatex ? " $\\pm$ " : " ±";
  if (style == IntervalStyle::kPlusMinus)
    return text + pm + number(std::max(value - low, high - value));
  return text + " [" + number(low) + ", " + number(high) + "]";
}

// Cells of one column of numbers, the best bold (NumberColumn without intervals or tests).
std::vector<std::string> NumberColumn(const std::vector<double>& values, int decimals, double scale,
                                      bool higher_is_better, bool bold_best, TableFormat format) {
  std::vector<std::string> cells(values.size());
  if (format == TableFormat::kCsv) {
    for (size_t i = 0; i < values.size(); ++i) cells[i] = RawNumber(values[i]);
    return cells;
  }
  const ColumnMarks marks = BestByValue(Shown(values, decimals, scale), higher_is_better);
  for (size_t i = 0; i < values.size(); ++i)
    cells[i] = Cell(values[i], {kNaN, kNaN}, bold_best && marks.bold[i], false, decimals, scale,
                    IntervalStyle::kNone, format);
  return cells;
}

// summary.json's "pairwise", indexed by (condition, metric) and then by the pair of rows.
class PairwiseIndex {
 public:
  explicit PairwiseIndex(const json& summary) : alpha_(1 - SummaryConfidence(summary)) {
    const auto pairwise = summary.find("pairwise");
    if (pairwise == summary.end()) return;
    if (!pairwise->is_array()) Fail("summary", "pairwise", "an array", Found(*pairwise));
    for (size_t i = 0; i < pairwise->size(); ++i) {
      const json& entry = (*pairwise)[i];
      const std::string at = fmt::format("pairwise[{}]", i);
      if (!entry.is_object() || !entry.contains("condition") || !entry["condition"].is_object() ||
          !entry.contains("metric") || !entry["metric"].is_string() || !entry.contains("pairs") ||
          !entry["pairs"].is_array())
        Fail("summary", at, "{\"condition\": {...}, \"metric\": \"...\", \"pairs\": [...]}",
             Found(entry));
      auto& tests = tests_[{entry["condition"], entry["metric"].get<std::string>()}];
      for (size_t k = 0; k < entry["pairs"].size(); ++k) {
        const json& pair = entry["pairs"][k];
        if (!pair.is_object() || !pair.contains("first") || !pair["first"].is_string() ||
            !pair.contains("second") || !pair["second"].is_string() || !pair.contains("p_holm") ||
            !pair["p_holm"].is_number())
          Fail("summary", fmt::format("{}.pairs[{}]", at, k),
               "{\"first\": name, \"second\": name, \"p_holm\": number, ...}", Found(pair));
        const std::string first = pair["first"], second = pair["second"];
        tests[{std::min(first, second), std::max(first, second)}] = pair["p_holm"].get<double>();
      }
    }
  }

  double alpha() const { return alpha_; }
  bool Has(const json& condition, const std::string& metric) const {
    return tests_.count({condition, metric}) > 0;
  }
  // The Holm-adjusted p of rows a and b, or NaN when they were not compared.
  double HolmP(const json& condition, const std::string& metric, const std::string& a,
               const std::string& b) const {
    const auto tests = tests_.find({condition, metric});
    if (tests == tests_.end()) return kNaN;
    const auto found = tests->second.find({std::min(a, b), std::max(a, b)});
    return found == tests->second.end() ? kNaN : found->second;
  }

 private:
  std::map<std::pair<json, std::string>, std::map<std::pair<std::string, std::string>, double>>
      tests_;
  double alpha_;
};

// The best row bold, and with it every row not significantly worse (ties shown as ties; a row
// never compared counts as a tie). Alone in bold, the best row is significantly better than
// every other: it gets the dagger and a note with its p against the runner-up.
ColumnMarks BestBySignificance(const std::vector<double>& shown,
                               const std::vector<std::string>& descriptors,
                               const PairwiseIndex& pairwise, const SummaryColumn& column,
                               const MetricInfo& metric) {
  ColumnMarks marks;
  marks.bold.assign(shown.size(), false);
  const int best = BestIndex(shown, metric.higher_is_better);
  if (best < 0) return marks;
  const size_t b = static_cast<size_t>(best);
  int runner_up = -1, others = 0;
  for (size_t i = 0; i < shown.size(); ++i) {
    if (std::isnan(shown[i])) continue;
    if (i == b || shown[i] == shown[b]) {
      marks.bold[i] = true;
      continue;
    }
    ++others;
    const double p = pairwise.HolmP(column.condition, metric.name, descriptors[b], descriptors[i]);
    marks.bold[i] = !(p < pairwise.alpha());
    if (runner_up < 0 ||
        (metric.higher_is_better ? shown[i] > shown[static_cast<size_t>(runner_up)]
                                 : shown[i] < shown[static_cast<size_t>(runner_up)]))
      runner_up = static_cast<int>(i);
  }
  if (others == 0 || std::count(marks.bold.begin(), marks.bold.end(), true) != 1) return marks;
  marks.dagger = best;
  marks.note = fmt::format(
      "{}: {} over the runner-up {}, p = {}", column.label, descriptors[b],
      descriptors[static_cast<size_t>(runner_up)],
      fmt::format("{:.2g}", pairwise.HolmP(column.condition, metric.name, descriptors[b],
                                           descriptors[static_cast<size_t>(runner_up)])));
  return marks;
}

std::string Experiment(const json& summary) {
  const auto it = summary.find("experiment");
  return it != summary.end() && it->is_string() ? it->get<std::string>() : "unnamed";
}

std::string MetricComment(const json& summary, const MetricInfo& metric) {
  return fmt::format("evalrun: experiment {}, metric {}: {}, {} is better, best in bold",
                     Experiment(summary), metric.name, metric.title,
                     metric.higher_is_better ? "higher" : "lower");
}

// A metric's tables (one, or one per descriptor in the grid layout, each with its title) and
// the footnotes of its daggers.
struct MetricTableText {
  std::vector<std::pair<std::string, Table>> tables;
  std::vector<std::string> notes;
};

// The grid layout's row axis: "object" when the summary has it (report --by-object), else the
// first axis; -1 for the columns layout.
int GridRowAxis(const std::vector<std::string>& keys, const TableOptions& options,
                TableFormat format) {
  if (format == TableFormat::kCsv || keys.empty()) return -1;
  if (options.layout == TableLayout::kColumns) return -1;
  if (options.layout == TableLayout::kAuto && keys.size() < 2) return -1;
  const auto object = std::find(keys.begin(), keys.end(), "object");
  return object != keys.end() ? static_cast<int>(object - keys.begin()) : 0;
}

// cells[column][descriptor] laid out as one table per descriptor: the row axis's values as
// rows, the other axes' combinations as columns.
std::vector<std::pair<std::string, Table>> GridTables(
    const std::vector<SummaryColumn>& columns, const std::vector<std::string>& descriptors,
    const std::vector<std::vector<std::string>>& cells, const std::vector<std::string>& keys,
    size_t row_axis, TableFormat format) {
  const std::string& row_key = keys[row_axis];
  std::vector<std::string> other_keys = keys;
  other_keys.erase(other_keys.begin() + static_cast<long>(row_axis));
  std::vector<std::string> row_labels, column_labels;
  std::vector<std::pair<size_t, size_t>> place;  // per condition: (row, column)
  for (const SummaryColumn& column : columns) {
    json rest = column.condition;
    const std::string row = column.condition.contains(row_key)
                                ? ValueText(column.condition.at(row_key))
                                : std::string("–");
    rest.erase(row_key);
    const std::string label = ConditionLabel(rest, other_keys);
    const auto index = [](std::vector<std::string>& labels, const std::string& text) {
      const auto found = std::find(labels.begin(), labels.end(), text);
      if (found != labels.end()) return static_cast<size_t>(found - labels.begin());
      labels.push_back(text);
      return labels.size() - 1;
    };
    place.emplace_back(index(row_labels, row), index(column_labels, label));
  }
  std::vector<std::pair<std::string, Table>> tables;
  for (size_t d = 0; d < descriptors.size(); ++d) {
    Table table;
    table.header.push_back(PlainText(AxisNames(keys)[row_axis], format));
    table.right_align.push_back(false);
    for (const std::string& label : column_labels) {
      table.header.push_back(PlainText(label, format));
      table.right_align.push_back(true);
    }
    std::vector<std::vector<std::string>> grid(
        row_labels.size(), std::vector<std::string>(column_labels.size(), Dash(format)));
    for (size_t c = 0; c < columns.size(); ++c) grid[place[c].first][place[c].second] = cells[c][d];
    for (size_t r = 0; r < row_labels.size(); ++r) {
      std::vector<std::string> row = {PlainText(row_labels[r], format)};
      row.insert(row.end(), grid[r].begin(), grid[r].end());
      table.AddRow(std::move(row));
    }
    tables.emplace_back(descriptors[d], std::move(table));
  }
  return tables;
}

MetricTableText MetricTable(const json& summary, const MetricInfo& metric, TableFormat format,
                            const TableOptions& options, const PairwiseIndex& pairwise) {
  const std::vector<SummaryColumn> columns = SummaryColumns(summary);
  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  MetricTableText out;
  const SummaryRows rows(summary);
  const double scale = metric.is_rate ? 100.0 : 1.0;
  const std::vector<std::string> keys = SweepKeys(summary);
  const int row_axis = GridRowAxis(keys, options, format);
  const bool heat_map = row_axis >= 0 && metric.is_rate && format == TableFormat::kHtml;
  std::vector<std::vector<std::string>> cells;  // per column
  for (const SummaryColumn& column : columns) {
    std::vector<double> values;
    std::vector<std::pair<double, double>> intervals;
    for (const std::string& descriptor : descriptors) {
      const json* row = rows.Find(descriptor, column.condition);
      values.push_back(row ? MetricValue(*row, metric) : kNaN);
      intervals.push_back(row ? MetricInterval(*row, metric) : std::pair{kNaN, kNaN});
    }
    if (format == TableFormat::kCsv) {
      cells.push_back(NumberColumn(values, metric.decimals, scale, false, false, format));
      continue;
    }
    const std::vector<double> shown = Shown(values, metric.decimals, scale);
    ColumnMarks marks = metric.paired && pairwise.Has(column.condition, metric.name)
                            ? BestBySignificance(shown, descriptors, pairwise, column, metric)
                            : BestByValue(shown, metric.higher_is_better);
    if (descriptors.size() < 2) marks = ColumnMarks();  // a single row is no contest
    marks.bold.resize(values.size(), false);
    if (!marks.note.empty()) out.notes.push_back(marks.note);
    std::vector<std::string> column_cells;
    for (size_t d = 0; d < descriptors.size(); ++d) {
      std::string cell =
          Cell(values[d], intervals[d], marks.bold[d], marks.dagger == static_cast<int>(d),
               metric.decimals, scale, options.intervals, format);
      // A grid of rates in HTML is a heat map: each cell shaded by its rate.
      if (heat_map && std::isfinite(values[d]))
        cell = fmt::format(
            "<span class=\"heat\" style=\"background:rgba(31,119,180,{:.2f})\">{}</span>",
            0.6 * std::clamp(values[d], 0.0, 1.0), cell);
      column_cells.push_back(std::move(cell));
    }
    cells.push_back(std::move(column_cells));
  }
  if (row_axis >= 0) {
    out.tables =
        GridTables(columns, descriptors, cells, keys, static_cast<size_t>(row_axis), format);
    return out;
  }
  Table table;
  table.header.push_back("descriptor");
  table.right_align.push_back(false);
  for (const SummaryColumn& column : columns) {
    table.header.push_back(PlainText(column.label, format));
    table.right_align.push_back(true);
  }
  for (size_t d = 0; d < descriptors.size(); ++d) {
    std::vector<std::string> row = {PlainText(descriptors[d], format)};
    for (const auto& column : cells) row.push_back(column[d]);
    table.AddRow(std::move(row));
  }
  out.tables.emplace_back("", std::move(table));
  return out;
}

// A metric's tables in `format`, each grid table under its descriptor's name.
std::string RenderTables(const MetricTableText& text, TableFormat format,
                         const std::string& latex_comment) {
  std::string out;
  for (const auto& [title, table] : text.tables) {
    if (!out.empty() && format != TableFormat::kHtml) out += "\n";
    if (!title.empty()) {
      if (format == TableFormat::kHtml) out += "<h4>" + XmlEscape(title) + "</h4>\n";
      if (format == TableFormat::kMarkdown) out += "**" + PlainText(title, format) + "**\n\n";
      if (format == TableFormat::kLatex) out += "\\textit{" + PlainText(title, format) + "}\\\\\n";
    }
    out += Render(table, format, title.empty() ? latex_comment : latex_comment + ", row " + title);
  }
  return out;
}

// The daggers' footnotes under a table.
std::string Notes(const std::vector<std::string>& notes, double alpha, TableFormat format) {
  if (notes.empty()) return "";
  const std::string dagger = format == TableFormat::kLatex ? "$^\\dagger$" : "†";
  std::string out = fmt::format(
      "{} significantly better than every other row (exact McNemar test, Holm-adjusted, p < "
      "{:g}): ",
      dagger, alpha);
  for (size_t i = 0; i < notes.size(); ++i) out += (i ? "; " : "") + PlainText(notes[i], format);
  return out + ".\n";
}

double Median(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

Table TimingTable(const json& summary, TableFormat format) {
  const std::vector<SummaryColumn> columns = SummaryColumns(summary);
  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  Table table;
  table.header = {"descriptor", "trials",     "failed",   "train views",
                  "train s",    "feature ms", "match ms", "pose ms"};
  table.right_align = {false, true, true, true, true, true, true, true};
  // Per column of the output: the values of each descriptor.
  std::vector<std::vector<double>> values(7, std::vector<double>(descriptors.size(), kNaN));
  const SummaryRows rows(summary);
  for (size_t d = 0; d < descriptors.size(); ++d) {
    double trials = 0, failed = 0;
    std::vector<double> feature, match, pose;
    for (const SummaryColumn& column : columns) {
      const json* row = rows.Find(descriptors[d], column.condition);
      if (!row) continue;
      auto count = [](double n) { return std::isnan(n) ? 0.0 : n; };
      trials += count(NumberAt(*row, {"n_trials"}));
      failed += count(NumberAt(*row, {"n_failed"}));
      if (std::isnan(values[2][d])) values[2][d] = NumberAt(*row, {"train", "views"});
      if (std::isnan(values[3][d])) values[3][d] = NumberAt(*row, {"train", "seconds"});
      feature.push_back(NumberAt(*row, {"time_ms", "feature", "median"}));
      match.push_back(NumberAt(*row, {"time_ms", "match", "median"}));
      pose.push_back(NumberAt(*row, {"time_ms", "pose", "median"}));
    }
    values[0][d] = trials;
    values[1][d] = failed;
    values[4][d] = Median(feature);
    values[5][d] = Median(match);
    values[6][d] = Median(pose);
  }
  // Counts are not contests; seconds and milliseconds are costs, so lowest is bold.
  const int decimals[7] = {0, 0, 0, 1, 2, 2, 2};
  const bool bold[7] = {false, false, false, true, true, true, true};
  std::vector<std::vector<std::string>> cells;
  for (size_t c = 0; c < 7; ++c)
    cells.push_back(NumberColumn(values[c], decimals[c], 1.0, false,
                                 bold[c] && descriptors.size() > 1, format));
  for (size_t d = 0; d < descriptors.size(); ++d) {
    std::vector<std::string> row = {PlainText(descriptors[d], format)};
    for (const auto& column : cells) row.push_back(column[d]);
    table.AddRow(std::move(row));
  }
  return table;
}

// One line per (descriptor, condition) with every statistic: the machine-readable report.
std::string LongFormCsv(const json& summary) {
  const std::vector<SummaryColumn> columns = SummaryColumns(summary);
  std::vector<std::string> keys = SweepKeys(summary);
  if (keys.empty())
    for (const SummaryColumn& column : columns)
      for (const auto& item : column.condition.items())
        if (std::find(keys.begin(), keys.end(), item.key()) == keys.end())
          keys.push_back(item.key());
  struct Stat {
    std::string column;
    std::vector<std::string> path;
    int bound = -1;  // 0 or 1: the low or high bound of the interval at path + "_ci"
  };
  std::vector<Stat> stats = {{"n_trials", {"n_trials"}},
                             {"n_failed", {"n_failed"}},
                             {"recognition_rate", {"recognition_rate"}},
                             {"pose_success_rate", {"pose_success_rate"}}};
  for (const char* error : {"rot_err_deg", "trans_err_mm"})
    for (const char* stat : {"mean", "median", "rmse"})
      stats.push_back({fmt::format("{}_{}", error, stat), {error, stat}});
  for (const char* stat : {"mean", "median"})
    stats.push_back({fmt::format("add_mm_{}", stat), {"add_mm", stat}});
  for (const char* stage : {"feature", "match", "pose", "render"})
    for (const char* stat : {"mean", "median", "p95"})
      stats.push_back({fmt::format("t_{}_ms_{}", stage, stat), {"time_ms", stage, stat}});
  stats.push_back({"train_views", {"train", "views"}});
  stats.push_back({"train_seconds", {"train", "seconds"}});
  // The headline values' interval bounds, after every existing column so readers by position
  // keep working.
  const std::vector<Stat> headline = {{"recognition_rate", {"recognition_rate"}},
                                      {"pose_success_rate", {"pose_success_rate"}},
                                      {"rot_err_deg_median", {"rot_err_deg", "median"}},
                                      {"trans_err_mm_median", {"trans_err_mm", "median"}},
                                      {"add_mm_median", {"add_mm", "median"}},
                                      {"t_feature_ms_median", {"time_ms", "feature", "median"}}};
  for (const Stat& stat : headline)
    for (int bound : {0, 1})
      stats.push_back({stat.column + (bound ? "_high" : "_low"), stat.path, bound});
  stats.push_back({"bop_ar_mssd", {"bop", "ar_mssd"}});
  stats.push_back({"bop_ar_mspd", {"bop", "ar_mspd"}});

  Table table;
  table.header.push_back("descriptor");
  for (const std::string& key : keys) table.header.push_back(key);
  for (const Stat& stat : stats) table.header.push_back(stat.column);
  const SummaryRows rows(summary);
  for (const std::string& descriptor : SummaryDescriptors(summary))
    for (const SummaryColumn& column : columns) {
      const json* row = rows.Find(descriptor, column.condition);
      if (!row) continue;
      std::vector<std::string> cells = {descriptor};
      for (const std::string& key : keys) {
        const auto it = column.condition.find(key);
        cells.push_back(it == column.condition.end() ? "" : ValueText(*it));
      }
      for (const Stat& stat : stats) {
        MetricInfo info;
        info.path = stat.path;
        if (stat.bound < 0) {
          cells.push_back(RawNumber(MetricValue(*row, info)));
          continue;
        }
        const std::pair<double, double> interval = MetricInterval(*row, info);
        cells.push_back(RawNumber(stat.bound ? interval.second : interval.first));
      }
      table.AddRow(std::move(cells));
    }
  return ToCsv(table);
}

}  // namespace

TableFormat ParseTableFormat(std::string_view text) {
  if (text == "md" || text == "markdown") return TableFormat::kMarkdown;
  if (text == "latex" || text == "tex") return TableFormat::kLatex;
  if (text == "csv") return TableFormat::kCsv;
  if (text == "html") return TableFormat::kHtml;
  throw InputError(fmt::format("table format: expected md|latex|csv|html, found \"{}\"", text));
}

namespace {

MetricInfo ParseMetricPath(const std::string& metric) {
  struct Family {
    const char* key;
    const char* what;
    const char* unit;
    std::vector<std::string> stats;  // allowed statistics, the first is the default
    int decimals;
    bool higher_is_better = false;
  };
  static const std::vector<Family> kFamilies = {
      {"rot_err_deg", "rotation error", "deg", {"median", "mean", "rmse"}, 1},
      {"trans_err_mm", "translation error", "mm", {"median", "mean", "rmse"}, 1},
      {"yaw_err_deg", "yaw error", "deg", {"median", "mean", "rmse"}, 1},
      {"localisation.winsz", "window size (image fraction)", "-", {"mean"}, 3},
      {"localisation.int", "object share in the window", "-", {"mean"}, 2, true},
      {"localisation.winnr", "rank of the right window", "-", {"mean"}, 2},
      {"add_mm", "ADD", "mm", {"median", "mean"}, 1},
      {"truth_distance", "distance to the true object's nearest view", "-", {"median", "mean"}, 3},
      {"time_ms.feature", "feature time", "ms", {"median", "mean", "p95"}, 2},
      {"time_ms.match", "match time", "ms", {"median", "mean", "p95"}, 2},
      {"time_ms.pose", "pose time", "ms", {"median", "mean", "p95"}, 2},
      {"time_ms.render", "render time", "ms", {"median", "mean", "p95"}, 2},
  };
  MetricInfo info;
  if (metric == "loc_rate" || metric == "yaw_within_30_rate" || metric == "yaw_mirror_rate") {
    info.name = metric;
    info.path = metric == "loc_rate" ? std::vector<std::string>{"localisation", "loc_rate"}
                                     : std::vector<std::string>{metric};
    info.title = metric == "loc_rate" ? "localisation rate, LOC (%)"
                 : metric == "yaw_within_30_rate"
                     ? "yaw within 30 deg (%)"
                     : "yaw mirrored, within 30 deg of a half turn (%)";
    info.is_rate = true;
    info.higher_is_better = metric != "yaw_mirror_rate";
    info.decimals = 1;
    return info;
  }
  if (metric == "bop.ar_mssd" || metric == "bop.ar_mspd") {
    info.name = metric;
    info.path = {"bop", metric.substr(4)};
    info.title = metric == "bop.ar_mssd" ? "BOP average recall of MSSD, AR_MSSD (%)"
                                         : "BOP average recall of MSPD, AR_MSPD (%)";
    info.is_rate = true;
    info.higher_is_better = true;
    info.decimals = 1;
    return info;
  }
  if (metric == "recognition_rate" || metric == "pose_success_rate") {
    info.name = metric;
    info.path = {metric};
    info.title = metric == "recognition_rate" ? "recognition rate (%)" : "pose success rate (%)";
    info.is_rate = true;
    info.higher_is_better = true;
    info.decimals = 1;
    return info;
  }
  for (const Family& family : kFamilies) {
    const std::string key = family.key;
    std::string stat;
    if (metric == key) {
      stat = family.stats.front();
    } else if (metric.size() > key.size() + 1 &&
               metric.compare(0, key.size() + 1, key + ".") == 0) {
      stat = metric.substr(key.size() + 1);
      if (std::find(family.stats.begin(), family.stats.end(), stat) == family.stats.end()) continue;
    } else {
      continue;
    }
    info.name = key + "." + stat;
    const size_t dot = key.find('.');
    info.path = dot == std::string::npos
                    ? std::vector<std::string>{key, stat}
                    : std::vector<std::string>{key.substr(0, dot), key.substr(dot + 1), stat};
    info.title = std::string(family.unit) == "-"
                     ? fmt::format("{} {}", stat, family.what)
                     : fmt::format("{} {} ({})", stat, family.what, family.unit);
    info.decimals = family.decimals;
    info.higher_is_better = family.higher_is_better;
    return info;
  }
  throw InputError(
      "metric: expected recognition_rate, pose_success_rate, rot_err_deg[.mean|.median|.rmse], "
      "trans_err_mm[.mean|.median|.rmse], yaw_err_deg[.mean|.median|.rmse], "
      "yaw_within_30_rate, yaw_mirror_rate, loc_rate, localisation.{winnr|winsz|int}, "
      "bop.ar_mssd, bop.ar_mspd, add_mm[.mean|.median], truth_distance[.mean|.median] or "
      "time_ms.{feature|match|pose|render}[.mean|.median|.p95], found \"" +
      metric + "\"");
}

}  // namespace

MetricInfo ParseMetric(const std::string& metric) {
  MetricInfo info = ParseMetricPath(metric);
  info.paired = info.name == "recognition_rate" || info.name == "pose_success_rate";
  return info;
}

double SummaryConfidence(const json& summary) {
  const auto statistics = summary.find("statistics");
  if (statistics == summary.end()) return 0.95;
  const double confidence = NumberOr(*statistics, "confidence", 0.95);
  return confidence >= 0.5 && confidence <= 0.999 ? confidence : 0.95;
}

double NumberAt(const json& node, std::initializer_list<const char*> path) {
  const json* at = &node;
  for (const char* key : path) {
    if (!at->is_object()) return kNaN;
    const auto it = at->find(key);
    if (it == at->end()) return kNaN;
    at = &*it;
  }
  return at->is_number() ? at->get<double>() : kNaN;
}

double NumberOr(const json& object, const char* key, double fallback) {
  const double value = NumberAt(object, {key});
  return std::isnan(value) ? fallback : value;
}

TableLayout ParseTableLayout(std::string_view text) {
  if (text == "auto") return TableLayout::kAuto;
  if (text == "columns") return TableLayout::kColumns;
  if (text == "grid") return TableLayout::kGrid;
  throw InputError(fmt::format("layout: expected auto|columns|grid, found \"{}\"", text));
}

IntervalStyle ParseIntervalStyle(std::string_view text) {
  if (text == "pm") return IntervalStyle::kPlusMinus;
  if (text == "bounds") return IntervalStyle::kBounds;
  if (text == "none") return IntervalStyle::kNone;
  throw InputError(fmt::format("intervals: expected pm|bounds|none, found \"{}\"", text));
}

std::pair<double, double> MetricInterval(const json& row, const MetricInfo& metric) {
  std::vector<std::string> interval_path = metric.path;
  interval_path.back() += "_ci";
  const json* node = &row;
  for (const std::string& key : interval_path) {
    if (!node->is_object()) return {kNaN, kNaN};
    const auto it = node->find(key);
    if (it == node->end()) return {kNaN, kNaN};
    node = &*it;
  }
  if (node->is_null()) return {kNaN, kNaN};
  if (!node->is_array() || node->size() != 2 || !(*node)[0].is_number() ||
      !(*node)[1].is_number()) {
    std::string path;
    for (const std::string& key : interval_path) path += (path.empty() ? "" : ".") + key;
    const auto descriptor = row.find("descriptor");
    Fail("summary",
         fmt::format("row {} {}: {}", descriptor == row.end() ? "?" : Found(*descriptor),
                     row.value("condition", json::object()).dump(), path),
         "[low, high] or null", Found(*node));
  }
  return {(*node)[0].get<double>(), (*node)[1].get<double>()};
}

double MetricValue(const json& row, const MetricInfo& metric) {
  const json* node = &row;
  for (const std::string& key : metric.path) {
    if (!node->is_object()) return kNaN;
    const auto it = node->find(key);
    if (it == node->end()) return kNaN;
    node = &*it;
  }
  if (node->is_null()) return kNaN;
  if (!node->is_number()) {
    std::string path;
    for (const std::string& key : metric.path) path += (path.empty() ? "" : ".") + key;
    const auto descriptor = row.find("descriptor");
    Fail("summary",
         fmt::format("row {} {}: {}", descriptor == row.end() ? "?" : Found(*descriptor),
                     row.value("condition", json::object()).dump(), path),
         "a number or null", Found(*node));
  }
  return node->get<double>();
}

void CheckSummaryShape(const json& summary, const std::string& source) {
  if (!summary.is_object()) Fail(source, "", "an object with a \"rows\" array", Found(summary));
  const auto rows = summary.find("rows");
  if (rows == summary.end()) Fail(source, "rows", "an array of rows", "none");
  if (!rows->is_array()) Fail(source, "rows", "an array of rows", Found(*rows));
  for (size_t i = 0; i < rows->size(); ++i) {
    const json& row = (*rows)[i];
    const std::string at = fmt::format("rows[{}]", i);
    if (!row.is_object()) Fail(source, at, "an object", Found(row));
    const auto descriptor = row.find("descriptor");
    if (descriptor == row.end()) Fail(source, at + ".descriptor", "a string", "none");
    if (!descriptor->is_string()) Fail(source, at + ".descriptor", "a string", Found(*descriptor));
    const auto condition = row.find("condition");
    if (condition == row.end()) Fail(source, at + ".condition", "an object", "none");
    if (!condition->is_object()) Fail(source, at + ".condition", "an object", Found(*condition));
  }
  if (const auto sweep = summary.find("sweep"); sweep != summary.end()) {
    if (!sweep->is_array()) Fail(source, "sweep", "an array of axes", Found(*sweep));
    for (size_t i = 0; i < sweep->size(); ++i) {
      const json& axis = (*sweep)[i];
      const std::string at = fmt::format("sweep[{}]", i);
      if (!axis.is_object()) Fail(source, at, "an object with \"key\" and \"values\"", Found(axis));
      const auto key = axis.find("key");
      if (key == axis.end() || !key->is_string())
        Fail(source, at + ".key", "a string", key == axis.end() ? "none" : Found(*key));
      const auto values = axis.find("values");
      if (values == axis.end() || !values->is_array() || values->empty())
        Fail(source, at + ".values", "a non-empty array",
             values == axis.end() ? "none" : Found(*values));
    }
  }
  if (const auto names = summary.find("descriptors"); names != summary.end()) {
    if (!names->is_array()) Fail(source, "descriptors", "an array of names", Found(*names));
    for (size_t i = 0; i < names->size(); ++i)
      if (!(*names)[i].is_string())
        Fail(source, fmt::format("descriptors[{}]", i), "a string", Found((*names)[i]));
  }
}

std::vector<std::string> SweepKeys(const json& summary) {
  std::vector<std::string> keys;
  const auto sweep = summary.find("sweep");
  if (sweep == summary.end() || !sweep->is_array()) return keys;
  for (const json& axis : *sweep) keys.push_back(axis.at("key").get<std::string>());
  return keys;
}

const json* FindSweepAxis(const json& summary, const std::string& key) {
  const auto sweep = summary.find("sweep");
  if (sweep == summary.end() || !sweep->is_array()) return nullptr;
  for (const json& axis : *sweep)
    if (axis.is_object() && axis.value("key", "") == key) return &axis;
  return nullptr;
}

std::vector<std::string> AxisNames(const std::vector<std::string>& keys) {
  std::vector<std::string> short_names;
  for (const std::string& key : keys) {
    const size_t dot = key.rfind('.');
    short_names.push_back(dot == std::string::npos ? key : key.substr(dot + 1));
  }
  // Clashes are judged on the short names, before any is replaced by its full key.
  std::vector<std::string> names = short_names;
  for (size_t i = 0; i < keys.size(); ++i)
    for (size_t j = 0; j < keys.size(); ++j)
      if (j != i && short_names[j] == short_names[i] && keys[j] != keys[i]) names[i] = keys[i];
  return names;
}

std::string ConditionLabel(const json& condition, const std::vector<std::string>& axis_order) {
  if (!condition.is_object() || condition.empty()) return "all";
  std::vector<std::string> keys;
  for (const std::string& key : axis_order)
    if (condition.contains(key)) keys.push_back(key);
  for (const auto& item : condition.items())  // std::map order: alphabetical
    if (std::find(keys.begin(), keys.end(), item.key()) == keys.end()) keys.push_back(item.key());
  const std::vector<std::string> names = AxisNames(keys);
  std::string label;
  for (size_t i = 0; i < keys.size(); ++i)
    label += (i ? ", " : "") + names[i] + "=" + ValueText(condition[keys[i]]);
  return label;
}

std::vector<SummaryColumn> SummaryColumns(const json& summary) {
  std::vector<json> conditions;
  const auto sweep = summary.find("sweep");
  if (sweep != summary.end() && sweep->is_array()) {
    conditions = Grid(*sweep);
  } else {
    for (const json& row : summary.at("rows")) {
      const json condition = row.value("condition", json::object());
      if (std::find(conditions.begin(), conditions.end(), condition) == conditions.end())
        conditions.push_back(condition);
    }
    if (conditions.empty()) conditions.push_back(json::object());
  }
  const std::vector<std::string> keys = SweepKeys(summary);
  std::vector<SummaryColumn> columns;
  for (json& condition : conditions) {
    std::string label = ConditionLabel(condition, keys);
    columns.push_back({std::move(condition), std::move(label)});
  }
  return columns;
}

std::vector<std::string> SummaryDescriptors(const json& summary) {
  std::vector<std::string> names;
  auto add = [&names](const std::string& name) {
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  };
  if (const auto listed = summary.find("descriptors");
      listed != summary.end() && listed->is_array())
    for (const json& name : *listed)
      if (name.is_string()) add(name.get<std::string>());
  for (const json& row : summary.at("rows"))
    if (row.contains("descriptor") && row["descriptor"].is_string())
      add(row["descriptor"].get<std::string>());
  return names;
}

SummaryRows::SummaryRows(const json& summary) {
  for (const json& row : summary.at("rows")) {
    const auto name = row.find("descriptor");
    const auto condition = row.find("condition");
    if (name != row.end() && name->is_string() && condition != row.end())
      rows_.emplace(std::make_pair(name->get<std::string>(), *condition), &row);  // first stays
  }
}

const json* SummaryRows::Find(const std::string& descriptor, const json& condition) const {
  const auto it = rows_.find(std::make_pair(descriptor, condition));
  return it == rows_.end() ? nullptr : it->second;
}

namespace {

// What the tables' marks and intervals mean, for the text above them.
std::string Legend(const json& summary, const TableOptions& options,
                   const PairwiseIndex& pairwise) {
  const std::vector<std::string> keys = SweepKeys(summary);
  const int row_axis = GridRowAxis(keys, options, TableFormat::kMarkdown);
  std::string text = row_axis < 0
                         ? std::string("Descriptors as rows, test conditions as columns.")
                         : fmt::format("One table per descriptor: {} as rows, {} as columns.",
                                       AxisNames(keys)[static_cast<size_t>(row_axis)],
                                       keys.size() > 1 ? "the other axes" : "the value");
  const auto statistics = summary.find("statistics");
  if (options.intervals != IntervalStyle::kNone && statistics != summary.end() &&
      statistics->is_object()) {
    const double confidence = SummaryConfidence(summary);
    const double bootstrap = NumberOr(*statistics, "bootstrap", 0);
    text += fmt::format(
        " Each value has its {:g} % interval, shown {} (Wilson score intervals for rates{}).",
        100 * confidence,
        options.intervals == IntervalStyle::kPlusMinus ? "as ± the larger distance to a bound"
                                                       : "as [low, high]",
        bootstrap > 0
            ? fmt::format(", percentile bootstrap of {:g} resamples for medians", bootstrap)
            : std::string());
    // A mean of recalls over thresholds is not one proportion: no Wilson interval.
    const json& rows = summary.at("rows");
    if (std::any_of(rows.begin(), rows.end(), [](const json& r) { return r.contains("bop"); }))
      text += " The BOP average recalls have none.";
  }
  if (summary.contains("pairwise"))
    return text + fmt::format(
                      " In the recognition and pose success tables bold marks the best row and "
                      "every row not significantly worse than it (exact McNemar test on the "
                      "shared test cases, Holm-adjusted over the column's pairs, p < {:g}): bold "
                      "rows are tied; † marks a best row significantly better than every other. "
                      "Other tables bold the best value.",
                      pairwise.alpha());
  return text + " The best value of each column is in bold.";
}

}  // namespace

std::string SummaryTable(const json& summary, TableFormat format, const std::string& metric,
                         const TableOptions& options) {
  CheckSummaryShape(summary, "summary");
  const MetricInfo info = ParseMetric(metric);
  const PairwiseIndex pairwise(summary);
  const MetricTableText text = MetricTable(summary, info, format, options, pairwise);
  std::string out = RenderTables(text, format, MetricComment(summary, info));
  const std::string notes = Notes(text.notes, pairwise.alpha(), format);
  if (notes.empty()) return out;
  if (format == TableFormat::kHtml) return out + "<p class=\"note\">" + notes + "</p>\n";
  return out + (format == TableFormat::kLatex ? "% " : "\n") + notes;
}

std::string SummaryReport(const json& summary, TableFormat format, const TableOptions& options) {
  CheckSummaryShape(summary, "summary");
  if (format == TableFormat::kCsv) return LongFormCsv(summary);
  const std::string experiment = Experiment(summary);
  const PairwiseIndex pairwise(summary);  // read once for every table
  const double alpha = pairwise.alpha();
  std::vector<std::string> metrics = {"recognition_rate", "pose_success_rate", "rot_err_deg",
                                      "trans_err_mm", "time_ms.feature"};
  // The BOP average recalls, in summaries that have them (written since they exist).
  const json& rows = summary.at("rows");
  if (std::any_of(rows.begin(), rows.end(), [](const json& r) { return r.contains("bop"); }))
    metrics.insert(metrics.begin() + 2, {"bop.ar_mssd", "bop.ar_mspd"});
  std::string out;
  const auto capitalised = [](std::string title) {
    title[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(title[0])));
    return title;
  };
  if (format == TableFormat::kHtml) {
    out += "<p class=\"legend\">" + XmlEscape(Legend(summary, options, pairwise)) + "</p>\n";
    for (const std::string& metric : metrics) {
      const MetricInfo info = ParseMetric(metric);
      const MetricTableText text = MetricTable(summary, info, format, options, pairwise);
      out +=
          "<h3>" + XmlEscape(capitalised(info.title)) + "</h3>\n" + RenderTables(text, format, "");
      if (const std::string notes = Notes(text.notes, alpha, format); !notes.empty())
        out += "<p class=\"note\">" + notes + "</p>\n";
    }
    out +=
        "<h3>Training and timing</h3>\n<p>Trials summed over conditions; times are the median "
        "over conditions of each condition's median, in ms.</p>\n" +
        ToHtml(TimingTable(summary, format));
    return out;
  }
  if (format == TableFormat::kMarkdown) {
    out += "# " + experiment + ": evalrun summary\n\n" + Legend(summary, options, pairwise) + "\n";
    for (const std::string& metric : metrics) {
      const MetricInfo info = ParseMetric(metric);
      const std::string title = capitalised(info.title);
      const MetricTableText text = MetricTable(summary, info, format, options, pairwise);
      out += "\n## " + title + "\n\n" + RenderTables(text, format, "");
      if (const std::string notes = Notes(text.notes, alpha, format); !notes.empty())
        out += "\n" + notes;
    }
    out +=
        "\n## Training and timing\n\nTrials summed over conditions; times are the median "
        "over conditions of each condition's median, in ms.\n\n";
    out += ToMarkdown(TimingTable(summary, format));
    return out;
  }
  // LaTeX: floats with captions and labels, ready for \input{summary.tex}.
  const std::string label = PlainText(experiment, TableFormat::kLatex);
  std::string label_key = experiment;  // \label takes no special characters
  for (char& c : label_key)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '-';
  out += "% evalrun summary of experiment " + experiment + "; needs \\usepackage{booktabs}\n";
  out += "% " + Legend(summary, options, pairwise) + "\n";
  auto float_table = [&](const std::string& body, const std::string& caption,
                         const std::string& key) {
    std::string tex = "\n\\begin{table}[ht]\n\\centering\n\\caption{" + caption + "}\n";
    tex += "\\label{tab:" + label_key + "-" + key + "}\n" + body + "\\end{table}\n";
    return tex;
  };
  for (const std::string& metric : metrics) {
    const MetricInfo info = ParseMetric(metric);
    const MetricTableText text = MetricTable(summary, info, format, options, pairwise);
    const std::string caption = fmt::format("{}: {}; {} is better, best in bold.", label,
                                            PlainText(info.title, TableFormat::kLatex),
                                            info.higher_is_better ? "higher" : "lower");
    std::string body = RenderTables(text, format, MetricComment(summary, info));
    if (const std::string notes = Notes(text.notes, alpha, format); !notes.empty())
      body += "\\par\\footnotesize " + notes;
    out += float_table(body, caption, info.name);
  }
  out += float_table(Render(TimingTable(summary, format), TableFormat::kLatex,
                            "evalrun: experiment " + experiment + ", training and timing"),
                     label +
                         ": trials summed over conditions; training views and seconds; median over "
                         "conditions of the median feature, match and pose times (ms).",
                     "timing");
  return out;
}

std::string ConfusionTables(const json& confusion, TableFormat format) {
  std::vector<std::string> axis_order;
  for (const json& axis : confusion.at("sweep")) axis_order.push_back(axis.at("key"));
  if (format == TableFormat::kCsv) {
    Table table;
    table.header = {"descriptor"};
    for (const std::string& key : axis_order) table.header.push_back(key);
    table.header.insert(table.header.end(), {"true_object", "predicted_object", "count"});
    for (const json& matrix : confusion.at("matrices")) {
      const auto objects = matrix.at("objects").get<std::vector<std::string>>();
      const auto counts = matrix.at("counts").get<std::vector<std::vector<size_t>>>();
      for (size_t t = 0; t < counts.size(); ++t)
        for (size_t p = 0; p < counts[t].size(); ++p) {
          if (counts[t][p] == 0) continue;
          std::vector<std::string> cells = {matrix.at("descriptor").get<std::string>()};
          for (const std::string& key : axis_order) {
            const json& value = matrix.at("condition").at(key);
            cells.push_back(value.is_string() ? value.get<std::string>() : value.dump());
          }
          cells.insert(cells.end(),
                       {t < objects.size() ? objects[t] : "none",
                        p < objects.size() ? objects[p] : "none", std::to_string(counts[t][p])});
          table.AddRow(std::move(cells));
        }
    }
    return ToCsv(table);
  }
  std::string out;
  for (const json& matrix : confusion.at("matrices")) {
    const auto objects = matrix.at("objects").get<std::vector<std::string>>();
    const auto counts = matrix.at("counts").get<std::vector<std::vector<size_t>>>();
    const std::string descriptor = matrix.at("descriptor").get<std::string>();
    const std::string condition = ConditionLabel(matrix.at("condition"), axis_order);
    const std::string title = descriptor + (condition.empty() ? "" : ", " + condition);
    Table table;
    table.header = {"true object"};
    table.right_align = {false};
    for (const std::string& object : objects) table.header.push_back(PlainText(object, format));
    table.header.push_back("none");
    table.right_align.resize(table.header.size(), true);
    for (size_t t = 0; t < counts.size(); ++t) {
      std::vector<std::string> cells = {t < objects.size() ? PlainText(objects[t], format)
                                                           : "none"};
      for (size_t p = 0; p < counts[t].size(); ++p) {
        if (counts[t][p] == 0) {
          cells.push_back(format == TableFormat::kLatex ? "." : "·");
          continue;
        }
        const std::string n = std::to_string(counts[t][p]);
        cells.push_back(p == t ? Bold(n, format) : n);
      }
      table.AddRow(std::move(cells));
    }
    if (!out.empty()) out += "\n";
    out += format == TableFormat::kLatex ? "" : "confusion: " + PlainText(title, format) + "\n\n";
    out += Render(table, format,
                  Experiment(confusion) + ": confusion of " + title + " (true x predicted)");
  }
  return out;
}

}  // namespace evalrun

namespace evalrun {

std::string PairwiseTables(const json& summary, TableFormat format) {
  CheckSummaryShape(summary, "summary");
  const PairwiseIndex index(summary);  // checks the entries' shape
  const auto pairwise = summary.find("pairwise");
  if (pairwise == summary.end() || pairwise->empty())
    return "no pairwise tests: the run has fewer than two rows (or was written before evalrun "
           "compared them)\n";
  const std::vector<std::string> keys = SweepKeys(summary);
  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  if (format == TableFormat::kCsv) {
    Table table;
    table.header = {"metric"};
    table.header.insert(table.header.begin(), keys.begin(), keys.end());
    for (const char* column :
         {"first", "second", "n", "both", "first_only", "second_only", "neither", "p", "p_holm"})
      table.header.push_back(column);
    for (const json& entry : *pairwise)
      for (const json& pair : entry["pairs"]) {
        std::vector<std::string> cells;
        for (const std::string& key : keys) {
          const auto value = entry["condition"].find(key);
          cells.push_back(value == entry["condition"].end() ? "" : ValueText(*value));
        }
        cells.push_back(entry["metric"].get<std::string>());
        for (const char* column : {"first", "second", "n", "both", "first_only", "second_only",
                                   "neither", "p", "p_holm"}) {
          const auto value = pair.find(column);
          cells.push_back(value == pair.end()        ? std::string()
                          : value->is_number_float() ? RawNumber(value->get<double>())
                                                     : ValueText(*value));
        }
        table.AddRow(std::move(cells));
      }
    return ToCsv(table);
  }
  std::string out;
  for (const json& entry : *pairwise) {
    const std::string metric = entry["metric"].get<std::string>();
    const std::string condition = ConditionLabel(entry["condition"], keys);
    // Discordant counts by ordered pair: (row only, column only).
    std::map<std::pair<std::string, std::string>, std::pair<long long, long long>> discordant;
    for (const json& pair : entry["pairs"]) {
      const std::string a = pair["first"], b = pair["second"];
      const auto a_only = static_cast<long long>(NumberOr(pair, "first_only", 0));
      const auto b_only = static_cast<long long>(NumberOr(pair, "second_only", 0));
      discordant[{a, b}] = {a_only, b_only};
      discordant[{b, a}] = {b_only, a_only};
    }
    Table table;
    table.header = {"row vs column"};
    table.right_align = {false};
    for (const std::string& d : descriptors) table.header.push_back(PlainText(d, format));
    table.right_align.resize(table.header.size(), true);
    for (const std::string& a : descriptors) {
      std::vector<std::string> cells = {PlainText(a, format)};
      for (const std::string& b : descriptors) {
        const double p = index.HolmP(entry["condition"], metric, a, b);
        if (a == b || std::isnan(p)) {
          cells.push_back(Dash(format));
          continue;
        }
        const auto [a_only, b_only] = discordant[{a, b}];
        const std::string text = fmt::format("{:.2g}", p);
        cells.push_back((p < index.alpha() ? Bold(text, format) : text) +
                        fmt::format(" ({}:{})", a_only, b_only));
      }
      table.AddRow(std::move(cells));
    }
    if (!out.empty()) out += "\n";
    if (format != TableFormat::kLatex)
      out += fmt::format(
          "pairwise {}, {}: Holm-adjusted exact McNemar p (right only in the row "
          ": right only in the column); bold below {:g}\n\n",
          PlainText(metric, format), PlainText(condition, format), index.alpha());
    out += Render(table, format,
                  fmt::format("{}: pairwise {} tests, {}", Experiment(summary), metric, condition));
  }
  return out;
}

}  // namespace evalrun
