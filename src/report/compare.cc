#include "report/compare.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "report/outcomes.h"
#include "report/table.h"

namespace evalrun {
namespace {

// Appends what `extra` has and `items` lacks, keeping the order of both.
template <typename T, typename Equal>
void AppendMissing(const std::vector<T>& extra, Equal equal, std::vector<T>* items) {
  for (const T& item : extra) {
    if (std::none_of(items->begin(), items->end(), [&](const T& x) { return equal(x, item); }))
      items->push_back(item);
  }
}

std::string LatexEscape(const std::string& text) { return PlainText(text, TableFormat::kLatex); }

std::string ExperimentName(const nlohmann::json& summary) {
  const auto it = summary.find("experiment");
  return it != summary.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

std::string CompareTable(const nlohmann::json& before, const nlohmann::json& after,
                         TableFormat format, const std::string& metric, double highlight) {
  const MetricInfo info = ParseMetric(metric);
  std::vector<std::string> descriptors = SummaryDescriptors(before);
  AppendMissing(
      SummaryDescriptors(after), [](const std::string& a, const std::string& b) { return a == b; },
      &descriptors);
  std::vector<SummaryColumn> columns = SummaryColumns(before);
  AppendMissing(
      SummaryColumns(after),
      [](const SummaryColumn& a, const SummaryColumn& b) { return a.condition == b.condition; },
      &columns);
  const double scale = info.is_rate ? 100.0 : 1.0;
  const SummaryRows before_rows(before), after_rows(after);
  // Rates with counts get the change's interval, paired when both runs hold outcomes of the
  // same test cases (the second run's confidence, else 95 %).
  const double confidence = SummaryConfidence(after);
  auto change_stats = [&](const std::string& descriptor, const SummaryColumn& column) {
    const nlohmann::json* a = before_rows.Find(descriptor, column.condition);
    const nlohmann::json* b = after_rows.Find(descriptor, column.condition);
    if (!info.paired || a == nullptr || b == nullptr) return RateChangeStats{};
    return CompareRates(*a, *b, info.name == "recognition_rate", confidence, "first run",
                        "second run");
  };
  auto value = [&](const nlohmann::json& summary, const std::string& descriptor,
                   const SummaryColumn& column) {
    const nlohmann::json* row =
        (&summary == &before ? before_rows : after_rows).Find(descriptor, column.condition);
    return row == nullptr ? std::nan("") : MetricValue(*row, info) * scale;
  };

  Table table;
  if (format == TableFormat::kCsv) {
    table.header = {"descriptor", "condition", "before",     "after",
                    "delta",      "delta_low", "delta_high", "p"};
    for (const std::string& descriptor : descriptors) {
      for (const SummaryColumn& column : columns) {
        const double a = value(before, descriptor, column) / scale;
        const double b = value(after, descriptor, column) / scale;
        const RateChangeStats stats = change_stats(descriptor, column);
        auto cell = [](double v) { return std::isnan(v) ? std::string() : fmt::format("{}", v); };
        table.AddRow({descriptor, column.label, cell(a), cell(b), cell(b - a),
                      cell(stats.change.low), cell(stats.change.high), cell(stats.p)});
      }
    }
    return ToCsv(table);
  }
  const bool latex = format == TableFormat::kLatex, html = format == TableFormat::kHtml;
  const std::string dash = latex ? "--" : "\u2013";
  table.header = {"descriptor"};
  for (const SummaryColumn& column : columns) table.header.push_back(column.label);
  table.right_align.assign(table.header.size(), true);
  table.right_align[0] = false;
  for (const std::string& descriptor : descriptors) {
    std::vector<std::string> cells{latex  ? LatexEscape(descriptor)
                                   : html ? XmlEscape(descriptor)
                                          : descriptor};
    for (const SummaryColumn& column : columns) {
      const double a = value(before, descriptor, column);
      const double b = value(after, descriptor, column);
      if (std::isnan(a) || std::isnan(b)) {
        cells.push_back(dash);
        continue;
      }
      const double delta = b - a;
      const RateChangeStats stats = change_stats(descriptor, column);
      std::string sure;  // the change's interval (in points) and, paired, McNemar's p
      if (!std::isnan(stats.change.low))
        sure = fmt::format(" [{:+.{}f}, {:+.{}f}]{}", 100 * stats.change.low, info.decimals,
                           100 * stats.change.high, info.decimals,
                           stats.paired ? fmt::format(", p {:.2g}", stats.p) : std::string());
      std::string cell =
          fmt::format("{:.{}f} ({:+.{}f}{})", b, info.decimals, delta, info.decimals, sure);
      // A rate with an interval stands out when the interval leaves out 0: a change the test
      // cases can tell from chance. Other values: when the change passes `highlight`.
      const bool stands_out = std::isnan(stats.change.low)
                                  ? std::abs(delta) > highlight
                                  : stats.change.low > 0 || stats.change.high < 0;
      if (stands_out)
        cell = latex ? "\\textbf{" + cell + "}" : html ? "<b>" + cell + "</b>" : "**" + cell + "**";
      cells.push_back(cell);
    }
    table.AddRow(std::move(cells));
  }
  if (html) {
    for (std::string& label : table.header) label = XmlEscape(label);
    return ToHtml(table);
  }
  if (!latex) return ToMarkdown(table);
  std::string out =
      fmt::format("% {} vs {}: {} (after, change)\n\\begin{{tabular}}{{l{}}}\n\\toprule\n",
                  LatexEscape(ExperimentName(before)), LatexEscape(ExperimentName(after)),
                  info.title, std::string(columns.size(), 'r'));
  auto line = [&out](const std::vector<std::string>& cells) {
    for (size_t i = 0; i < cells.size(); ++i) out += (i ? " & " : "") + cells[i];
    out += " \\\\\n";
  };
  std::vector<std::string> header{"descriptor"};
  for (const SummaryColumn& column : columns) header.push_back(LatexEscape(column.label));
  line(header);
  out += "\\midrule\n";
  for (const auto& row : table.rows) line(row);
  out += "\\bottomrule\n\\end{tabular}\n";
  return out;
}

}  // namespace evalrun
