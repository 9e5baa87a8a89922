#include "report/plan_report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <fmt/format.h>

#include "report/summary_tables.h"
#include "report/table.h"
#include "stats/sample_size.h"
#include "util/error.h"

namespace evalrun {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MeanOf(const std::vector<double>& values) {
  double sum = 0;
  size_t n = 0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++n;
  return n == 0 ? kNaN : sum / static_cast<double>(n);
}

// What an earlier run of the config measured.
struct Measured {
  double case_ms = kNaN;                   // render + preprocess per test case
  std::map<std::string, double> trial_ms;  // feature + match + pose per trial, by row
  double train_seconds = 0;
  double median_rate = kNaN;  // of the rows' recognition rates
  double discordant = kNaN;   // median share of test cases two rows disagree on
};

Measured Measure(const nlohmann::json& summary) {
  Measured m;
  std::map<std::string, std::vector<double>> per_row;
  std::vector<double> case_ms;
  std::map<std::string, double> train;
  std::vector<double> rates;
  for (const nlohmann::json& row : summary.at("rows")) {
    const std::string name = row.value("descriptor", "");
    per_row[name].push_back(NumberAt(row, {"time_ms", "feature", "mean"}) +
                            NumberAt(row, {"time_ms", "match", "mean"}) +
                            NumberAt(row, {"time_ms", "pose", "mean"}));
    case_ms.push_back(NumberAt(row, {"time_ms", "render", "mean"}) +
                      NumberAt(row, {"time_ms", "preprocess", "mean"}));
    if (const double seconds = NumberAt(row, {"train", "seconds"}); std::isfinite(seconds))
      train.emplace(name, seconds);  // shared by the conditions: the first
    // Only what a rate can be: a summary another program wrote may hold anything.
    if (const double rate = NumberAt(row, {"recognition_rate"}); rate >= 0 && rate <= 1)
      rates.push_back(rate);
  }
  if (!rates.empty()) {
    std::sort(rates.begin(), rates.end());
    m.median_rate = rates[rates.size() / 2];
  }
  m.case_ms = MeanOf(case_ms);
  for (const auto& [name, values] : per_row) m.trial_ms[name] = MeanOf(values);
  for (const auto& [name, seconds] : train) m.train_seconds += seconds;
  std::vector<double> shares;
  if (const auto pairwise = summary.find("pairwise"); pairwise != summary.end())
    for (const nlohmann::json& entry : *pairwise)
      if (entry.is_object() && entry.contains("metric") && entry["metric"] == "recognition_rate" &&
          entry.contains("pairs"))
        for (const nlohmann::json& pair : entry["pairs"]) {
          const double n = NumberAt(pair, {"n"});
          const double share =
              (NumberAt(pair, {"first_only"}) + NumberAt(pair, {"second_only"})) / n;
          if (n > 0 && share > 0 && share <= 1) shares.push_back(share);
        }
  if (!shares.empty()) {
    std::sort(shares.begin(), shares.end());
    m.discordant = shares[shares.size() / 2];
  }
  return m;
}

// The smallest difference below `rate` that `views` test cases detect, NaN beyond 0.5.
double SmallestUnpaired(double rate, size_t views, double confidence, double power) {
  for (double delta = 0.001; delta <= 0.5 && rate - delta >= 0; delta += 0.001)
    if (ViewsToDetectUnpaired(rate, -delta, confidence, power) <= views) return delta;
  return kNaN;
}

double SmallestPaired(double discordant, size_t views, double confidence, double power) {
  for (double delta = 0.001; delta < discordant; delta += 0.001)
    if (ViewsToDetectPaired(discordant, delta, confidence, power) <= views) return delta;
  return kNaN;
}

std::string Points(double fraction) {
  return std::isnan(fraction) ? "none: too few cases"
                              : fmt::format("{:.1f} points", 100 * fraction);
}

std::string Duration(double seconds) {
  if (seconds < 120) return fmt::format("{:.0f} s", seconds);
  if (seconds < 7200) return fmt::format("{:.1f} min", seconds / 60);
  return fmt::format("{:.1f} h", seconds / 3600);
}

}  // namespace

std::string PlanReport(const Experiment& experiment, size_t object_count,
                       const nlohmann::json* previous, const std::string& previous_path,
                       const PlanQuestion& question) {
  const ExperimentOptions& options = experiment.options;
  const double confidence = options.report.confidence;
  const std::vector<std::vector<nlohmann::json>> conditions = SweepConditions(options.sweep);
  std::vector<size_t> cases;  // per condition
  for (const auto& values : conditions) {
    const Experiment condition = ApplyCondition(experiment, values);
    cases.push_back(condition.options.scenes.files.empty()
                        ? object_count * static_cast<size_t>(condition.options.test.MaxCount())
                        : condition.options.scenes.files.size());
  }
  size_t total_cases = 0;
  for (size_t n : cases) total_cases += n;
  const size_t rows = experiment.descriptors.size();
  size_t trained_rows = 0;
  std::string names;
  for (const DescriptorEntry& entry : experiment.descriptors) {
    names += (names.empty() ? "" : ", ") + entry.label;
    trained_rows += entry.descriptor != nullptr;
  }
  const auto [fewest, most] = std::minmax_element(cases.begin(), cases.end());
  std::string out = fmt::format("# plan: {} ({})\n\n", options.name, experiment.config_path);
  Table size;
  size.header = {"", "count"};
  size.AddRow({"conditions", std::to_string(conditions.size())});
  size.AddRow({"test cases per condition", *fewest == *most
                                               ? std::to_string(*fewest)
                                               : fmt::format("{} to {}", *fewest, *most)});
  size.AddRow({"test cases", std::to_string(total_cases)});
  size.AddRow({"rows", fmt::format("{} ({})", rows, names)});
  size.AddRow({"trials", std::to_string(total_cases * rows)});
  size.AddRow(
      {"training views",
       fmt::format("{} per object and trained row, {} in all (cached after a first run)",
                   options.train.MaxCount(),
                   static_cast<size_t>(options.train.MaxCount()) * object_count * trained_rows)});
  out += ToMarkdown(size);

  Measured measured;
  if (previous) {
    measured = Measure(*previous);
    double test_ms = static_cast<double>(total_cases) * measured.case_ms;
    for (const DescriptorEntry& entry : experiment.descriptors) {
      const auto found = measured.trial_ms.find(entry.label);
      test_ms += static_cast<double>(total_cases) *
                 (found == measured.trial_ms.end() ? kNaN : found->second);
    }
    out += "\n";
    if (std::isfinite(test_ms))
      out += fmt::format(
          "Estimated from {}'s mean per-stage times: {} of test work, about {} on {} thread{}; "
          "training {} more unless cached.\n",
          previous_path, Duration(test_ms / 1000), Duration(test_ms / 1000 / question.threads),
          question.threads, question.threads == 1 ? "" : "s", Duration(measured.train_seconds));
    else
      out += fmt::format("{} lacks the times of some of these rows: no estimate.\n", previous_path);
  }

  const double rate = std::isfinite(question.rate)          ? question.rate
                      : std::isfinite(measured.median_rate) ? measured.median_rate
                                                            : 0.8;
  const char* rate_source = std::isfinite(question.rate)          ? "--rate"
                            : std::isfinite(measured.median_rate) ? "the earlier run's median"
                                                                  : "the default";
  const double power = question.power;
  out += fmt::format(
      "\nWhat {} test cases per condition can tell apart ({:g} % two-sided, {:g} % power), below "
      "a recognition rate of {:.1f} % ({}):\n\n",
      *fewest, 100 * confidence, 100 * power, 100 * rate, rate_source);
  std::vector<double> shares = {0.05, 0.1, 0.2};
  if (std::isfinite(measured.discordant) && measured.discordant > 0)
    shares.push_back(measured.discordant);
  Table detectable;
  detectable.header = {"comparison", "smallest difference"};
  detectable.AddRow(
      {"two independent rates", Points(SmallestUnpaired(rate, *fewest, confidence, power))});
  for (size_t i = 0; i < shares.size(); ++i)
    detectable.AddRow({fmt::format("paired, pipelines disagree on {:.1f} % of cases{}",
                                   100 * shares[i], i == 3 ? " (the earlier run's median)" : ""),
                       Points(SmallestPaired(shares[i], *fewest, confidence, power))});
  out += ToMarkdown(detectable);

  if (question.detect > 0) {
    const double delta = question.detect;
    if (rate - delta < 0)
      throw InputError(fmt::format(
          "--detect: expected a difference below the rate {:.3f}, found {}", rate, delta));
    Table needed;
    needed.header = {"comparison", "test cases per condition"};
    needed.AddRow({"two independent rates",
                   std::to_string(ViewsToDetectUnpaired(rate, -delta, confidence, power))});
    for (size_t i = 0; i < shares.size(); ++i) {
      if (shares[i] <= delta) continue;
      needed.AddRow({fmt::format("paired, pipelines disagree on {:.1f} % of cases{}",
                                 100 * shares[i], i == 3 ? " (the earlier run's median)" : ""),
                     std::to_string(ViewsToDetectPaired(shares[i], delta, confidence, power))});
    }
    out += fmt::format("\nTo detect {:.1f} points below {:.1f} %:\n\n", 100 * delta, 100 * rate) +
           ToMarkdown(needed);
  }
  return out;
}

}  // namespace evalrun
