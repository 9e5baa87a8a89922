#include "report/robustness.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include <fmt/format.h>

#include "perturb/corruption.h"
#include "report/plots.h"
#include "report/summary_tables.h"
#include "util/error.h"
#include "util/files.h"
#include "util/log.h"

namespace evalrun {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kClean = "clean";
constexpr const char* kMetrics[] = {"recognition_rate", "pose_success_rate"};

json OrNull(double value) { return std::isfinite(value) ? json(value) : json(); }

double Mean(const std::vector<double>& values, int* defined = nullptr) {
  double sum = 0;
  int n = 0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++n;
  if (defined) *defined = n;
  return n ? sum / n : kNaN;
}

// A shard holds some test cases of every condition: its scores would be a part's.
bool IsShard(const json& summary) {
  const auto shard = summary.find("shard");
  return shard != summary.end() && shard->is_string() && *shard != "1/1";
}

const char* GroupOf(const std::string& corruption) {
  const CorruptionSpec* spec = FindCorruption(corruption);
  return spec ? spec->group : "other";
}

// The inputs of the scores: per descriptor the clean error and E[corruption][severity index].
struct Errors {
  double clean = kNaN;
  std::map<std::string, std::vector<double>> by_corruption;
};

// `severities` without 0 (severity 0 is clean under every name).
Errors ReadErrors(const json& summary, const SummaryRows& rows, const std::string& descriptor,
                  const MetricInfo& metric, const std::vector<std::string>& corruptions,
                  const std::vector<json>& severities, const std::string& source) {
  Errors errors;
  const auto error_at = [&](const std::string& name, const json& severity) {
    const json condition = {{kCorruptionNameKey, name}, {kCorruptionSeverityKey, severity}};
    const json* row = rows.Find(descriptor, condition);
    const double rate = row ? MetricValue(*row, metric) : kNaN;
    if (!std::isfinite(rate))
      throw InputError(fmt::format(
          "{}: rows: expected a {} for {} at {}, found {}: every condition of the suite needs "
          "scored trials",
          source, metric.name, descriptor, ConditionLabel(condition, SweepKeys(summary)),
          row ? "none (no scored trials)" : "no row"));
    return 1 - rate;
  };
  std::vector<double> clean;
  for (const std::string& name : corruptions) {
    for (const json& severity : severities) {
      const double e = error_at(name, severity);
      if (name == kClean || severity == 0)
        clean.push_back(e);
      else
        errors.by_corruption[name].push_back(e);
    }
  }
  errors.clean = Mean(clean);
  return errors;
}

json ScoreMetric(const json& summary, const MetricInfo& metric, const std::string& reference,
                 const std::vector<std::string>& corruptions, const std::vector<json>& severities,
                 const std::string& source) {
  const SummaryRows rows(summary);
  std::map<std::string, Errors> errors;
  for (const std::string& d : SummaryDescriptors(summary))
    errors[d] = ReadErrors(summary, rows, d, metric, corruptions, severities, source);
  const Errors& ref = errors.at(reference);
  json out_rows = json::array();
  for (const std::string& d : SummaryDescriptors(summary)) {
    const Errors& e = errors.at(d);
    json scored = {{"descriptor", d}, {"clean_error", OrNull(e.clean)}};
    std::vector<double> ces, rces, all;
    std::map<std::string, std::vector<double>> group_ces;
    json by_corruption = json::object();
    for (const auto& [name, values] : e.by_corruption) {
      const std::vector<double>& ref_values = ref.by_corruption.at(name);
      double sum = 0, ref_sum = 0, loss = 0, ref_loss = 0;
      for (size_t s = 0; s < values.size(); ++s) {
        sum += values[s];
        ref_sum += ref_values[s];
        loss += values[s] - e.clean;
        ref_loss += ref_values[s] - ref.clean;
        all.push_back(values[s]);
      }
      const double ce = ref_sum > 0 ? sum / ref_sum : kNaN;
      // A reference that does not lose by the corruption (ESF and every colour corruption)
      // leaves nothing to normalise by.
      const double rce = ref_loss > 1e-12 && std::isfinite(e.clean) ? loss / ref_loss : kNaN;
      ces.push_back(ce);
      rces.push_back(rce);
      group_ces[GroupOf(name)].push_back(ce);
      by_corruption[name] = {{"errors", values}, {"ce", OrNull(ce)}, {"rce", OrNull(rce)}};
    }
    int n_ce = 0, n_rce = 0;
    scored["mean_error"] = OrNull(Mean(all));
    scored["mce"] = OrNull(Mean(ces, &n_ce));
    scored["rmce"] = OrNull(Mean(rces, &n_rce));
    scored["n_ce"] = n_ce;
    scored["n_rce"] = n_rce;
    json groups = json::object();
    for (const auto& [group, values] : group_ces) groups[group] = OrNull(Mean(values));
    scored["groups"] = groups;
    scored["corruptions"] = by_corruption;
    out_rows.push_back(std::move(scored));
  }
  // Leaderboard order: mCE, undefined last; ties keep the summary's order.
  std::stable_sort(out_rows.begin(), out_rows.end(), [](const json& a, const json& b) {
    const double x = a["mce"].is_number() ? a["mce"].get<double>() : HUGE_VAL;
    const double y = b["mce"].is_number() ? b["mce"].get<double>() : HUGE_VAL;
    return x < y;
  });
  return {{"metric", metric.name}, {"title", metric.title}, {"rows", out_rows}};
}

}  // namespace

bool IsCorruptionSuite(const json& summary) {
  return FindSweepAxis(summary, kCorruptionNameKey) != nullptr &&
         FindSweepAxis(summary, kCorruptionSeverityKey) != nullptr;
}

json MakeRobustness(const json& summary, const std::string& reference, const std::string& source) {
  CheckSummaryShape(summary, source);
  const json* names = FindSweepAxis(summary, kCorruptionNameKey);
  const json* levels = FindSweepAxis(summary, kCorruptionSeverityKey);
  if (names == nullptr || levels == nullptr)
    throw InputError(fmt::format(
        "{}: sweep: expected the corruption suite's axes {} and {} (configs/corruptions.json), "
        "found {}",
        source, kCorruptionNameKey, kCorruptionSeverityKey,
        SweepKeys(summary).empty() ? "no sweep"
                                   : fmt::format("{}", fmt::join(SweepKeys(summary), ", "))));
  if (summary.at("sweep").size() != 2)
    throw InputError(fmt::format(
        "{}: sweep: expected only the corruption suite's two axes, found {} axes ({}): score "
        "each value of the others as a run of its own",
        source, summary.at("sweep").size(), fmt::join(SweepKeys(summary), ", ")));
  if (IsShard(summary))
    throw InputError(fmt::format(
        "{}: shard: expected a whole run (1/1) to score, found {}: merge the shards first", source,
        summary.at("shard").get<std::string>()));
  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  if (std::find(descriptors.begin(), descriptors.end(), reference) == descriptors.end())
    throw InputError(fmt::format("{}: reference: expected one of the run's rows ({}), found \"{}\"",
                                 source, fmt::join(descriptors, ", "), reference));
  std::vector<std::string> corruptions;
  json corruption_list = json::array();
  bool has_clean = false;
  for (const json& name : names->at("values")) {
    if (!name.is_string() || std::find(corruptions.begin(), corruptions.end(),
                                       name.get<std::string>()) != corruptions.end())
      throw InputError(fmt::format("{}: sweep: {}: expected distinct corruption names, found {}",
                                   source, kCorruptionNameKey, name.dump()));
    corruptions.push_back(name.get<std::string>());
    if (corruptions.back() == kClean) {
      has_clean = true;
      continue;
    }
    corruption_list.push_back({{"name", name}, {"group", GroupOf(name)}});
  }
  std::vector<json> severities;
  json severity_list = json::array();
  for (const json& severity : levels->at("values")) {
    if (!severity.is_number_integer() || severity < 0 || severity > 5 ||
        std::find(severities.begin(), severities.end(), severity) != severities.end())
      throw InputError(
          fmt::format("{}: sweep: {}: expected distinct severities from 0 to 5, found {}", source,
                      kCorruptionSeverityKey, severity.dump()));
    severities.push_back(severity);
    if (severity != 0) severity_list.push_back(severity);
  }
  if (severity_list.empty() || corruption_list.empty())
    throw InputError(fmt::format(
        "{}: sweep: expected a corruption ({}) at a severity of 1 or more ({}), found none", source,
        kCorruptionNameKey, kCorruptionSeverityKey));
  const bool clean_level =
      std::find(severities.begin(), severities.end(), json(0)) != severities.end();
  if (!has_clean && !clean_level)
    throw InputError(fmt::format(
        "{}: sweep: expected a clean condition ({} \"clean\" or {} 0) for the relative scores, "
        "found none",
        source, kCorruptionNameKey, kCorruptionSeverityKey));
  std::vector<std::string> scored(std::begin(kMetrics), std::end(kMetrics));
  // The BOP average recall of MSSD where every row has one (summaries since it exists, objects
  // with model points).
  const json& rows = summary.at("rows");
  if (!rows.empty() && std::all_of(rows.begin(), rows.end(), [](const json& row) {
        return std::isfinite(MetricValue(row, ParseMetric("bop.ar_mssd")));
      }))
    scored.push_back("bop.ar_mssd");
  json metrics = json::array();
  for (const std::string& metric : scored)
    metrics.push_back(
        ScoreMetric(summary, ParseMetric(metric), reference, corruptions, severities, source));
  const auto experiment = summary.find("experiment");
  return {{"experiment",
           experiment != summary.end() && experiment->is_string() ? *experiment : json("")},
          {"reference", reference},
          {"descriptors", descriptors},
          {"corruptions", corruption_list},
          {"severities", severity_list},
          {"metrics", metrics}};
}

namespace {

std::string Percent(const json& value, TableFormat format) {
  if (!value.is_number()) return Dash(format);
  return fmt::format("{:.1f}", 100 * value.get<double>());
}

std::vector<std::string> Groups(const json& robustness) {
  std::vector<std::string> groups;
  for (const json& c : robustness.at("corruptions")) {
    const std::string group = c.at("group");
    if (std::find(groups.begin(), groups.end(), group) == groups.end()) groups.push_back(group);
  }
  return groups;
}

// Which of `values` are the lowest as shown (to 0.1 %); none with fewer than two values.
std::vector<bool> Lowest(const std::vector<double>& values) {
  std::vector<bool> marks(values.size(), false);
  if (values.size() < 2) return marks;
  const auto shown = [](double v) { return std::round(v * 1000) / 1000; };
  double best = HUGE_VAL;
  for (double v : values)
    if (std::isfinite(v)) best = std::min(best, shown(v));
  for (size_t i = 0; i < values.size(); ++i)
    marks[i] = std::isfinite(values[i]) && shown(values[i]) == best;
  return marks;
}

// "recognition rate (%)" -> "recognition rate": every number here is in percent.
std::string RateName(const json& metric) {
  const std::string title = metric.at("title");
  return title.substr(0, title.find(" ("));
}

double Number(const json& value) { return value.is_number() ? value.get<double>() : kNaN; }

std::string LongCsv(const json& robustness) {
  Table table;
  table.header = {"metric",      "descriptor", "corruption", "group",
                  "clean_error", "mean_error", "ce",         "rce"};
  const auto raw = [](const json& v) {
    return v.is_number() ? fmt::format("{}", v.get<double>()) : "";
  };
  for (const json& metric : robustness.at("metrics"))
    for (const json& row : metric.at("rows")) {
      const std::string m = metric.at("metric"), d = row.at("descriptor");
      table.AddRow({m, d, "all", "", raw(row["clean_error"]), raw(row["mean_error"]),
                    raw(row["mce"]), raw(row["rmce"])});
      for (const json& c : robustness.at("corruptions")) {
        const json& scored = row.at("corruptions").at(c.at("name").get<std::string>());
        table.AddRow({m, d, c.at("name"), c.at("group"), raw(row["clean_error"]),
                      raw(json(Mean(scored.at("errors").get<std::vector<double>>()))),
                      raw(scored["ce"]), raw(scored["rce"])});
      }
    }
  return ToCsv(table);
}

}  // namespace

namespace {

// One rate's leaderboard: rank, pipeline, clean and mean error, mCE, RmCE, mCE per group.
Table Leaderboard(const json& metric, const std::vector<std::string>& groups, TableFormat format) {
  const json& rows = metric.at("rows");
  Table board;
  board.header = {"rank", "pipeline", "clean err", "mean err", "mCE", "RmCE"};
  for (const std::string& group : groups) board.header.push_back("mCE " + group);
  board.right_align.assign(board.header.size(), true);
  board.right_align[1] = false;
  std::vector<std::vector<double>> columns(board.header.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    const json& row = rows[r];
    std::vector<std::string> cells = {std::to_string(r + 1),
                                      PlainText(row.at("descriptor"), format)};
    std::vector<json> values = {row["clean_error"], row["mean_error"], row["mce"], row["rmce"]};
    for (const std::string& group : groups) values.push_back(row.at("groups").value(group, json()));
    for (size_t v = 0; v < values.size(); ++v) {
      cells.push_back(Percent(values[v], format));
      columns[2 + v].push_back(Number(values[v]));
    }
    board.AddRow(std::move(cells));
  }
  for (size_t c = 2; c < columns.size(); ++c) {
    const std::vector<bool> lowest = Lowest(columns[c]);
    for (size_t r = 0; r < lowest.size(); ++r)
      if (lowest[r]) board.rows[r][c] = Bold(board.rows[r][c], format);
  }
  return board;
}

// One rate's CE per corruption: corruptions as rows, so ten pipelines fit a page; the best
// pipeline of each corruption bold.
Table PerCorruption(const json& robustness, const json& metric, TableFormat format) {
  const json& rows = metric.at("rows");
  Table per;
  per.header = {"corruption", "group"};
  for (const json& row : rows) per.header.push_back(PlainText(row.at("descriptor"), format));
  per.right_align.assign(per.header.size(), true);
  per.right_align[0] = per.right_align[1] = false;
  for (const json& c : robustness.at("corruptions")) {
    const std::string name = c.at("name");
    std::vector<std::string> cells = {PlainText(name, format), PlainText(c.at("group"), format)};
    std::vector<double> values;
    for (const json& row : rows) {
      const json& ce = row.at("corruptions").at(name).at("ce");
      cells.push_back(Percent(ce, format));
      values.push_back(Number(ce));
    }
    const std::vector<bool> lowest = Lowest(values);
    for (size_t r = 0; r < lowest.size(); ++r)
      if (lowest[r]) cells[2 + r] = Bold(cells[2 + r], format);
    per.AddRow(std::move(cells));
  }
  return per;
}

std::string Heading(const std::string& text, TableFormat format) {
  switch (format) {
    case TableFormat::kMarkdown:
      return "### " + PlainText(text, format) + "\n\n";
    case TableFormat::kHtml:
      return "<h3>" + XmlEscape(text) + "</h3>\n";
    case TableFormat::kLatex:
      return "% " + text + "\n";
    case TableFormat::kCsv:
      break;
  }
  return std::string();
}

}  // namespace

std::string RobustnessTables(const json& robustness, TableFormat format) {
  if (format == TableFormat::kCsv) return LongCsv(robustness);
  const std::string reference = robustness.at("reference");
  const std::string experiment = robustness.value("experiment", "");
  const std::vector<std::string> groups = Groups(robustness);
  std::string out;
  for (const json& metric : robustness.at("metrics")) {
    const std::string title = metric.at("title"), rate = RateName(metric);
    out += Heading(fmt::format("{}: {} leaderboard (error = 1 - rate; CE relative to {}; all in %)",
                               experiment, rate, reference),
                   format);
    out += Render(Leaderboard(metric, groups, format), format,
                  fmt::format("evalrun: experiment {}, corruption errors of the {} in %, lower is "
                              "better, reference {}",
                              experiment, title, reference));
    out += "\n" + Heading(fmt::format("{}: {} CE per corruption (%, {} = 100)", experiment, rate,
                                      reference),
                          format);
    out += Render(PerCorruption(robustness, metric, format), format,
                  fmt::format("evalrun: experiment {}, CE per corruption of the {} in %, "
                              "reference {}",
                              experiment, title, reference));
    out += "\n";
  }
  const std::string note = fmt::format(
      "CE: the pipeline's errors summed over the severities over {}'s (100: as good as {}). "
      "RmCE: the same for the loss against each one's clean error (below 0: fewer errors than on "
      "clean views); '{}' where {} does not lose by the corruption. Bold: the lowest value.",
      reference, reference, Dash(format), reference);
  out += format == TableFormat::kHtml    ? "<p class=\"note\">" + XmlEscape(note) + "</p>\n"
         : format == TableFormat::kLatex ? "% " + note + "\n"
                                         : note + "\n";
  return out;
}

std::vector<std::pair<std::string, std::string>> RobustnessPlots(const json& robustness) {
  std::vector<std::pair<std::string, std::string>> plots;
  const std::vector<std::string> groups = Groups(robustness);
  const std::vector<double> severities = robustness.at("severities").get<std::vector<double>>();
  const std::string experiment = robustness.value("experiment", "");
  for (const json& metric : robustness.at("metrics")) {
    for (const std::string& group : groups) {
      LinePlot plot;
      plot.percent = true;
      plot.title = fmt::format("{}: {} error, {}", experiment, RateName(metric), group);
      plot.x_label = "severity (0: clean)";
      plot.y_label = "error (%), mean over the group's corruptions";
      plot.x_min = 0;
      plot.x_max = severities.empty() ? 5 : *std::max_element(severities.begin(), severities.end());
      // Colours follow the summary's row order, as in every other plot, not the leaderboard's.
      const auto order = robustness.at("descriptors").get<std::vector<std::string>>();
      for (const json& row : metric.at("rows")) {
        PlotSeries series;
        series.name = row.at("descriptor");
        series.colour =
            static_cast<size_t>(std::find(order.begin(), order.end(), series.name) - order.begin());
        series.style = series.colour / 10;
        if (row["clean_error"].is_number())
          series.points.emplace_back(0, 100 * row["clean_error"].get<double>());
        for (size_t s = 0; s < severities.size(); ++s) {
          std::vector<double> errors;
          for (const json& c : robustness.at("corruptions"))
            if (c.at("group") == group)
              errors.push_back(row.at("corruptions")
                                   .at(c.at("name").get<std::string>())
                                   .at("errors")
                                   .at(s)
                                   .get<double>());
          series.points.emplace_back(severities[s], 100 * Mean(errors));
        }
        std::sort(series.points.begin(),
                  series.points.end());  // the axis may list them in any order
        plot.series.push_back(std::move(series));
      }
      std::string file = "robustness_" + metric.at("metric").get<std::string>() + "_" + group;
      std::replace(file.begin(), file.end(), ' ', '_');
      std::replace(file.begin(), file.end(), '.', '_');  // bop.ar_mssd
      file += ".svg";
      plots.emplace_back(file, LinePlotSvg(plot));
    }
  }
  return plots;
}

std::string DefaultReference(const json& summary) {
  const std::vector<std::string> descriptors = SummaryDescriptors(summary);
  if (descriptors.empty() ||
      std::find(descriptors.begin(), descriptors.end(), "esf") != descriptors.end())
    return "esf";
  return descriptors.front();
}

bool WriteRobustnessFiles(const std::string& folder, const json& summary, bool plots) {
  // Files of an earlier run into this folder would pass for this one's.
  const auto remove_stale = [&folder] {
    std::error_code ec;
    for (const char* file : {"robustness.md", "robustness.tex", "robustness.csv"})
      std::filesystem::remove(folder + "/" + file, ec);
    if (!std::filesystem::is_directory(folder + "/plots", ec)) return;
    for (const auto& entry : std::filesystem::directory_iterator(folder + "/plots", ec))
      if (entry.path().filename().string().rfind("robustness_", 0) == 0)
        std::filesystem::remove(entry.path(), ec);
  };
  remove_stale();
  if (!IsCorruptionSuite(summary) || IsShard(summary)) return false;  // silently: not an error
  json robustness;
  try {
    robustness = MakeRobustness(summary, DefaultReference(summary), folder + "/summary.json");
  } catch (const InputError& e) {
    Log(LogLevel::kWarning, "no corruption scores: {}", e.what());
    return false;
  }
  WriteFileAtomic(folder + "/robustness.md", RobustnessTables(robustness, TableFormat::kMarkdown));
  WriteFileAtomic(folder + "/robustness.tex", RobustnessTables(robustness, TableFormat::kLatex));
  WriteFileAtomic(folder + "/robustness.csv", RobustnessTables(robustness, TableFormat::kCsv));
  if (plots) {
    std::error_code ec;
    std::filesystem::create_directories(folder + "/plots", ec);
    for (const auto& [file, svg] : RobustnessPlots(robustness))
      WriteFileAtomic(folder + "/plots/" + file, svg);
  }
  return true;
}

}  // namespace evalrun
