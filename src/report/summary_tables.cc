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

std::string LatexEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      default:
        out += c;
    }
  }
  return out;
}

// ToMarkdown does not escape; a '|' in a string sweep value would split the cell.
std::string MarkdownEscape(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string PlainText(const std::string& text, TableFormat format) {
  switch (format) {
    case TableFormat::kLatex:
      return LatexEscape(text);
    case TableFormat::kMarkdown:
      return MarkdownEscape(text);
    case TableFormat::kCsv:
      break;
  }
  return text;
}

// CSV keeps the stored number: shortest text that reads back to the same double.
std::string RawNumber(double value) {
  return std::isnan(value) ? std::string() : fmt::format("{}", value);
}

std::string Dash(TableFormat format) {
  return format == TableFormat::kLatex ? "--" : format == TableFormat::kMarkdown ? "–" : "";
}

std::string Bold(const std::string& text, TableFormat format) {
  if (format == TableFormat::kLatex) return "\\textbf{" + text + "}";
  if (format == TableFormat::kMarkdown) return "**" + text + "**";
  return text;
}

// Cells of one column of numbers, the best bold. Ties are decided on the shown (rounded) value
// so two cells that read the same are both bold or neither.
std::vector<std::string> NumberColumn(const std::vector<double>& values, int decimals, double scale,
                                      bool higher_is_better, bool bold_best, TableFormat format) {
  std::vector<std::string> cells(values.size());
  if (format == TableFormat::kCsv) {
    for (size_t i = 0; i < values.size(); ++i) cells[i] = RawNumber(values[i]);
    return cells;
  }
  const double unit = std::pow(10.0, decimals);
  std::vector<double> shown(values.size(), kNaN);
  double best = kNaN;
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) continue;
    shown[i] = std::round(values[i] * scale * unit);
    if (std::isnan(best) || (higher_is_better ? shown[i] > best : shown[i] < best)) best = shown[i];
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isnan(shown[i])) {
      cells[i] = Dash(format);
      continue;
    }
    const std::string text = fmt::format("{:.{}f}", shown[i] / unit + 0.0, decimals);
    cells[i] = bold_best && shown[i] == best ? Bold(text, format) : text;
  }
  return cells;
}

// booktabs: rules instead of vertical lines, as journals ask for.
std::string ToLatex(const Table& table, const std::string& comment) {
  std::string spec;
  for (size_t c = 0; c < table.header.size(); ++c)
    spec += c < table.right_align.size() && table.right_align[c] ? 'r' : 'l';
  auto line = [](const std::vector<std::string>& cells) {
    std::string out;
    for (size_t c = 0; c < cells.size(); ++c) out += (c ? " & " : "") + cells[c];
    return out + " \\\\\n";
  };
  std::string out = "% " + comment + "\n";
  out += "\\begin{tabular}{" + spec + "}\n\\toprule\n" + line(table.header) + "\\midrule\n";
  for (const auto& row : table.rows) out += line(row);
  return out + "\\bottomrule\n\\end{tabular}\n";
}

std::string Render(const Table& table, TableFormat format, const std::string& latex_comment) {
  switch (format) {
    case TableFormat::kMarkdown:
      return ToMarkdown(table);
    case TableFormat::kLatex:
      return ToLatex(table, latex_comment);
    case TableFormat::kCsv:
      return ToCsv(table);
  }
  return "";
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

Table MetricTable(const json& summary, const MetricInfo& metric, TableFormat format) {
  const std::vector<SummaryColumn> columns = SummaryColumns(summary);
  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  Table table;
  table.header.push_back("descriptor");
  table.right_align.push_back(false);
  for (const SummaryColumn& column : columns) {
    table.header.push_back(PlainText(column.label, format));
    table.right_align.push_back(true);
  }
  const SummaryRows rows(summary);
  std::vector<std::vector<std::string>> cells;  // per column
  for (const SummaryColumn& column : columns) {
    std::vector<double> values;
    for (const std::string& descriptor : descriptors) {
      const json* row = rows.Find(descriptor, column.condition);
      values.push_back(row ? MetricValue(*row, metric) : kNaN);
    }
    cells.push_back(NumberColumn(values, metric.decimals, metric.is_rate ? 100.0 : 1.0,
                                 metric.higher_is_better, descriptors.size() > 1, format));
  }
  for (size_t d = 0; d < descriptors.size(); ++d) {
    std::vector<std::string> row = {PlainText(descriptors[d], format)};
    for (const auto& column : cells) row.push_back(column[d]);
    table.AddRow(std::move(row));
  }
  return table;
}

double Median(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Number(const json& row, std::initializer_list<const char*> path) {
  const json* node = &row;
  for (const char* key : path) {
    if (!node->is_object()) return kNaN;
    const auto it = node->find(key);
    if (it == node->end()) return kNaN;
    node = &*it;
  }
  return node->is_number() ? node->get<double>() : kNaN;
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
      trials += count(Number(*row, {"n_trials"}));
      failed += count(Number(*row, {"n_failed"}));
      if (std::isnan(values[2][d])) values[2][d] = Number(*row, {"train", "views"});
      if (std::isnan(values[3][d])) values[3][d] = Number(*row, {"train", "seconds"});
      feature.push_back(Number(*row, {"time_ms", "feature", "median"}));
      match.push_back(Number(*row, {"time_ms", "match", "median"}));
      pose.push_back(Number(*row, {"time_ms", "pose", "median"}));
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
        cells.push_back(RawNumber(MetricValue(*row, info)));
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
  throw InputError(fmt::format("table format: expected md|latex|csv, found \"{}\"", text));
}

MetricInfo ParseMetric(const std::string& metric) {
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
      "add_mm[.mean|.median], truth_distance[.mean|.median] or "
      "time_ms.{feature|match|pose|render}[.mean|.median|.p95], found \"" +
      metric + "\"");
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

std::string SummaryTable(const json& summary, TableFormat format, const std::string& metric) {
  CheckSummaryShape(summary, "summary");
  const MetricInfo info = ParseMetric(metric);
  return Render(MetricTable(summary, info, format), format, MetricComment(summary, info));
}

std::string SummaryReport(const json& summary, TableFormat format) {
  CheckSummaryShape(summary, "summary");
  if (format == TableFormat::kCsv) return LongFormCsv(summary);
  const std::string experiment = Experiment(summary);
  const std::vector<std::string> metrics = {"recognition_rate", "pose_success_rate", "rot_err_deg",
                                            "trans_err_mm", "time_ms.feature"};
  std::string out;
  if (format == TableFormat::kMarkdown) {
    out += "# " + experiment + ": evalrun summary\n\n";
    out +=
        "Descriptors as rows, test conditions as columns; the best value of each column is "
        "in bold.\n";
    for (const std::string& metric : metrics) {
      const MetricInfo info = ParseMetric(metric);
      std::string title = info.title;
      title[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(title[0])));
      out += "\n## " + title + "\n\n" + ToMarkdown(MetricTable(summary, info, format));
    }
    out +=
        "\n## Training and timing\n\nTrials summed over conditions; times are the median "
        "over conditions of each condition's median, in ms.\n\n";
    out += ToMarkdown(TimingTable(summary, format));
    return out;
  }
  // LaTeX: floats with captions and labels, ready for \input{summary.tex}.
  const std::string label = LatexEscape(experiment);
  std::string label_key = experiment;  // \label takes no special characters
  for (char& c : label_key)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '-';
  out += "% evalrun summary of experiment " + experiment + "; needs \\usepackage{booktabs}\n";
  auto float_table = [&](const std::string& body, const std::string& caption,
                         const std::string& key) {
    std::string tex = "\n\\begin{table}[ht]\n\\centering\n\\caption{" + caption + "}\n";
    tex += "\\label{tab:" + label_key + "-" + key + "}\n" + body + "\\end{table}\n";
    return tex;
  };
  for (const std::string& metric : metrics) {
    const MetricInfo info = ParseMetric(metric);
    const std::string caption =
        fmt::format("{}: {}; {} is better, best in bold.", label, LatexEscape(info.title),
                    info.higher_is_better ? "higher" : "lower");
    out += float_table(ToLatex(MetricTable(summary, info, format), MetricComment(summary, info)),
                       caption, info.name);
  }
  out += float_table(ToLatex(TimingTable(summary, format),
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
    out += format == TableFormat::kLatex ? "" : "confusion: " + title + "\n\n";
    out += Render(table, format,
                  Experiment(confusion) + ": confusion of " + title + " (true x predicted)");
  }
  return out;
}

}  // namespace evalrun
