#include "report/run_report.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "metrics/aggregate.h"
#include "report/outcomes.h"
#include "report/plots.h"
#include "report/robustness.h"
#include "report/summary_tables.h"
#include "report/table.h"
#include "runner/scene_source.h"
#include "stats/intervals.h"
#include "stats/significance.h"
#include "util/error.h"
#include "util/files.h"
#include "util/random.h"

namespace evalrun {
namespace {

// The fixed columns of trials.csv, from TrialRow::VisitColumns: before the sweep's columns
// ("trial", "descriptor") and after them.
struct ColumnNames {
  std::vector<std::string> leading, trailing;
  bool after_condition = false;
  template <class T>
  void operator()(const char* name, const T&) {
    (after_condition ? trailing : leading).push_back(name);
  }
  void JsonOnly(const char*, bool) {}
  void Condition(const std::vector<nlohmann::json>&) { after_condition = true; }
  void Extras(const std::map<std::string, double>&) {}
};

const ColumnNames& Columns() {
  static const ColumnNames names = [] {
    ColumnNames n;
    const TrialRow row;
    TrialRow::VisitColumns(row, n);
    return n;
  }();
  return names;
}

std::string Number(double value) { return std::isnan(value) ? "" : fmt::format("{}", value); }

// A sweep value as a CSV cell: strings bare, everything else as JSON.
std::string SweepCell(const nlohmann::json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

// One row's cells, in the header's order (`extras`: the extra columns' names).
class CsvCells {
 public:
  CsvCells(const std::vector<std::string>& extras, std::vector<std::string>* cells)
      : extras_(extras), cells_(*cells) {}
  void operator()(const char*, double value) { cells_.push_back(Number(value)); }
  void operator()(const char*, bool value) { cells_.push_back(value ? "1" : "0"); }
  void operator()(const char*, const std::string& value) { cells_.push_back(value); }
  void operator()(const char*, TrialStatus value) {
    cells_.push_back(std::string(StatusName(value)));
  }
  void operator()(const char*, const std::vector<double>& values) {
    cells_.push_back(fmt::format("{}", fmt::join(values, " ")));
  }
  template <class T>
  void operator()(const char*, const T& value) {
    cells_.push_back(std::to_string(value));
  }
  void JsonOnly(const char*, bool) {}
  void Condition(const std::vector<nlohmann::json>& values) {
    for (const nlohmann::json& value : values) cells_.push_back(SweepCell(value));
  }
  void Extras(const std::map<std::string, double>& extras) {
    for (const std::string& name : extras_) {
      const auto found = extras.find(name);
      cells_.push_back(found == extras.end() ? "" : Number(found->second));
    }
  }

 private:
  const std::vector<std::string>& extras_;
  std::vector<std::string>& cells_;
};

// One sweep axis's values by the trials.csv cell each is written as.
using SweepCells = std::map<std::string, const nlohmann::json*>;

// One line's cells into a row; errors name the file, the line and the column.
class CsvParser {
 public:
  CsvParser(const std::string& path, size_t line, const std::vector<std::string>& header,
            const std::vector<std::string>& cells, const std::vector<SweepCells>& sweep)
      : path_(path), line_(line), header_(header), c_(cells), sweep_(sweep) {}

  void operator()(const char*, double& value) {
    if (c_[i_].empty()) {
      value = TrialRow::kNaN;
      ++i_;
      return;
    }
    value = Real();
  }
  void operator()(const char*, bool& value) {
    if (c_[i_] != "0" && c_[i_] != "1") throw Fail("0 or 1");
    value = c_[i_++] == "1";
  }
  void operator()(const char*, std::string& value) { value = c_[i_++]; }
  void operator()(const char*, TrialStatus& value) {
    const std::optional<TrialStatus> status = ParseStatus(c_[i_]);
    if (!status) throw Fail("a status (ok, failed, rejected, refine_failed, not_found, unscored)");
    value = *status;
    ++i_;
  }
  // Space-separated, exactly 12 of them (R row-major and t), or an empty cell.
  void operator()(const char*, std::vector<double>& values) {
    values.clear();
    const char* at = c_[i_].c_str();
    while (*at != '\0') {
      char* end = nullptr;
      values.push_back(std::strtod(at, &end));
      if (end == at) throw Fail("space-separated numbers");
      at = end;
      while (*at == ' ') ++at;
    }
    if (!values.empty() && values.size() != 12) throw Fail("12 numbers or nothing");
    ++i_;
  }
  template <class T>
  void operator()(const char*, T& value) {
    char* end = nullptr;
    const long long parsed = std::strtoll(c_[i_].c_str(), &end, 10);
    if (c_[i_].empty() || *end != '\0') throw Fail("an integer");
    value = static_cast<T>(parsed);
    ++i_;
  }
  void JsonOnly(const char*, bool&) {}
  void Condition(std::vector<nlohmann::json>& values) {
    for (const SweepCells& axis : sweep_) {
      const auto match = axis.find(c_[i_]);
      if (match == axis.end()) throw Fail("one of the sweep's values");
      values.push_back(*match->second);
      ++i_;
    }
  }
  void Extras(std::map<std::string, double>& extras) {
    for (; i_ < c_.size(); ++i_) {
      if (c_[i_].empty()) continue;
      char* end = nullptr;
      const double value = std::strtod(c_[i_].c_str(), &end);
      if (*end != '\0') throw Fail("a number");
      extras[header_[i_]] = value;
    }
  }

 private:
  double Real() {
    char* end = nullptr;
    const double value = std::strtod(c_[i_].c_str(), &end);
    if (*end != '\0') throw Fail("a number");
    ++i_;
    return value;
  }
  InputError Fail(const char* what) const {
    return InputError(fmt::format("{}: line {}: {}: expected {}, found \"{}\"", path_, line_,
                                  header_[i_], what, c_[i_]));
  }

  const std::string& path_;
  size_t line_;
  const std::vector<std::string>& header_;
  const std::vector<std::string>& c_;
  const std::vector<SweepCells>& sweep_;
  size_t i_ = 0;
};

nlohmann::json Json(double value) {
  return std::isnan(value) ? nlohmann::json(nullptr) : nlohmann::json(value);
}

// part / whole, null for an empty whole.
nlohmann::json Share(size_t part, size_t whole) {
  return whole == 0 ? nlohmann::json(nullptr)
                    : nlohmann::json(static_cast<double>(part) / static_cast<double>(whole));
}

nlohmann::json StatsJson(const ErrorStats& stats, bool with_rmse) {
  nlohmann::json j{{"mean", Json(stats.mean)}, {"median", Json(stats.median)}};
  if (with_rmse) {
    j["rmse"] = Json(stats.rmse);
    j["p95"] = Json(stats.p95);
    j["n"] = stats.count;
  }
  return j;
}

nlohmann::json TimeJson(std::vector<double> values) {
  const ErrorStats stats = Summarize(std::move(values));
  return {{"mean", Json(stats.mean)}, {"median", Json(stats.median)}, {"p95", Json(stats.p95)}};
}

nlohmann::json IntervalJson(const Interval& interval) {
  if (std::isnan(interval.low)) return nullptr;
  return nlohmann::json::array({interval.low, interval.high});
}

// The intervals of one summary row: Wilson for rates, the seeded bootstrap for means and
// medians (its seed from the experiment's, the row's and the value's names, so every interval
// is a function of its values alone, whatever the shard or thread that scored them).
class RowIntervals {
 public:
  RowIntervals(const SummaryPlan& plan, std::string row_name)
      : plan_(plan), row_name_(std::move(row_name)) {}

  // Null for an empty whole, and for a part beyond it (rows read back from an edited
  // trials.csv can say pose_ok without correct).
  nlohmann::json Rate(size_t part, size_t whole) const {
    if (part > whole) return nullptr;
    return IntervalJson(WilsonInterval(part, whole, plan_.confidence));
  }
  // The intervals of the aggregated rates and errors into `row`: the *_ci of every rate
  // AggregateTrials counts, mean_ci and median_ci of every error.
  void AddTo(const RowSummary& s, size_t correct_and_posed, nlohmann::json* row) const {
    (*row)["recognition_rate_ci"] = Rate(s.n_correct, s.n_trials);
    (*row)["pose_success_rate_ci"] = Rate(s.n_pose_ok, s.n_trials);
    (*row)["pose_success_rate_of_correct_ci"] = Rate(correct_and_posed, s.n_correct);
    nlohmann::json top_k = nlohmann::json::array();
    for (size_t count : s.n_top_k) top_k.push_back(Rate(count, s.n_trials));
    (*row)["top_k_rates_ci"] = std::move(top_k);
    AddBootstrap(s.values.rot_err_deg, "rot_err_deg", &(*row)["rot_err_deg"]);
    AddBootstrap(s.values.trans_err_mm, "trans_err_mm", &(*row)["trans_err_mm"]);
    AddBootstrap(s.values.yaw_err_deg, "yaw_err_deg", &(*row)["yaw_err_deg"]);
    AddBootstrap(s.values.add_mm, "add_mm", &(*row)["add_mm"]);
    AddBootstrap(s.values.adds_mm, "adds_mm", &(*row)["adds_mm"]);
  }
  // mean_ci and median_ci of `values` into `stats` (a StatsJson / TimeJson object).
  void AddBootstrap(const std::vector<double>& values, const char* name,
                    nlohmann::json* stats) const {
    for (const auto& [key, statistic] :
         {std::pair{"mean_ci", Statistic::kMean}, std::pair{"median_ci", Statistic::kMedian}})
      (*stats)[key] = IntervalJson(
          BootstrapInterval(values, statistic, plan_.bootstrap, plan_.confidence,
                            DeriveSeed(plan_.seed, {"bootstrap", row_name_, name, key})));
  }

 private:
  const SummaryPlan& plan_;
  std::string row_name_;
};

// A group's outcomes in trial order, from its rows' scores (scores[i] of group[i]).
std::vector<TrialOutcome> Outcomes(const std::vector<const TrialRow*>& group,
                                   const std::vector<TrialScore>& scores) {
  std::vector<TrialOutcome> outcomes;
  for (size_t i = 0; i < group.size(); ++i)
    outcomes.push_back({group[i]->trial, scores[i].correct, scores[i].pose_ok});
  std::sort(outcomes.begin(), outcomes.end(),
            [](const TrialOutcome& a, const TrialOutcome& b) { return a.trial < b.trial; });
  for (size_t i = 1; i < outcomes.size(); ++i)
    if (outcomes[i].trial == outcomes[i - 1].trial)
      throw InputError(fmt::format(
          "trials.csv: trial {}: expected one row per trial and descriptor, found two for \"{}\"",
          outcomes[i].trial, group.front()->descriptor));
  return outcomes;
}

nlohmann::json ConditionJson(const std::vector<SweepAxis>& sweep,
                             const std::vector<nlohmann::json>& values) {
  nlohmann::json condition = nlohmann::json::object();
  for (size_t i = 0; i < sweep.size(); ++i) condition[sweep[i].key] = values[i];
  return condition;
}

// The sweep as summary.json and the confusion JSON carry it.
nlohmann::json SweepJson(const std::vector<SweepAxis>& sweep) {
  nlohmann::json json = nlohmann::json::array();
  for (const SweepAxis& axis : sweep) {
    json.push_back({{"key", axis.key}, {"values", axis.values}});
    if (!axis.also.empty()) json.back()["also"] = axis.also;
  }
  return json;
}

// The scored trials of `rows` by (condition, descriptor): group c * descriptors + d, conditions
// in SweepConditions(plan.sweep) order. A scene without ground truth has nothing to score; a
// detection is not a trial.
std::vector<std::vector<const TrialRow*>> GroupTrials(
    const SummaryPlan& plan, const std::vector<std::vector<nlohmann::json>>& conditions,
    const std::vector<TrialRow>& rows) {
  const size_t descriptor_count = plan.descriptors.size();
  std::map<std::vector<nlohmann::json>, size_t> condition_index;
  for (size_t c = 0; c < conditions.size(); ++c) condition_index[conditions[c]] = c;
  std::map<std::string, size_t> descriptor_index;
  for (size_t d = 0; d < descriptor_count; ++d) descriptor_index[plan.descriptors[d]] = d;
  std::vector<std::vector<const TrialRow*>> groups(conditions.size() * descriptor_count);
  for (const TrialRow& row : rows) {
    if (row.detection || row.status == TrialStatus::kUnscored) continue;
    const auto c = condition_index.find(row.condition);
    const auto d = descriptor_index.find(row.descriptor);
    // Rows read back from an edited trials.csv can name what the summary's plan lacks.
    if (c == condition_index.end() || d == descriptor_index.end())
      throw InputError(fmt::format(
          "trials.csv: trial {}: expected a descriptor and condition of the run's summary.json, "
          "found descriptor \"{}\" under {}",
          row.trial, row.descriptor, nlohmann::json(row.condition).dump()));
    groups[c->second * descriptor_count + d->second].push_back(&row);
  }
  return groups;
}

// summary.json's "pairwise": per condition and rate, every pair of rows with shared trials,
// McNemar's exact p and Holm's adjustment over the condition's pairs.
nlohmann::json PairwiseJson(const SummaryPlan& plan,
                            const std::vector<std::vector<nlohmann::json>>& conditions,
                            const std::vector<std::vector<TrialOutcome>>& outcomes) {
  const size_t descriptors = plan.descriptors.size();
  nlohmann::json pairwise = nlohmann::json::array();
  for (size_t c = 0; c < conditions.size(); ++c)
    for (const auto& [metric, field] : {std::pair{"recognition_rate", &TrialOutcome::correct},
                                        std::pair{"pose_success_rate", &TrialOutcome::pose_ok}}) {
      nlohmann::json pairs = nlohmann::json::array();
      std::vector<double> p_values;
      for (size_t a = 0; a < descriptors; ++a)
        for (size_t b = a + 1; b < descriptors; ++b) {
          const PairedCounts counts =
              PairOutcomes(outcomes[c * descriptors + a], outcomes[c * descriptors + b], field);
          if (counts.n() == 0) continue;
          p_values.push_back(McNemarExactP(counts.first_only, counts.second_only));
          pairs.push_back({{"first", plan.descriptors[a]},
                           {"second", plan.descriptors[b]},
                           {"n", counts.n()},
                           {"both", counts.both},
                           {"first_only", counts.first_only},
                           {"second_only", counts.second_only},
                           {"neither", counts.neither},
                           {"p", p_values.back()}});
        }
      if (pairs.empty()) continue;
      const std::vector<double> adjusted = HolmAdjust(p_values);
      for (size_t i = 0; i < pairs.size(); ++i) pairs[i]["p_holm"] = adjusted[i];
      pairwise.push_back({{"condition", ConditionJson(plan.sweep, conditions[c])},
                          {"metric", metric},
                          {"pairs", std::move(pairs)}});
    }
  return pairwise;
}

}  // namespace

SummaryPlan SummaryPlan::Of(const Experiment& experiment, const std::vector<TrainInfo>& train) {
  SummaryPlan plan;
  plan.experiment = experiment.options.name;
  plan.sweep = experiment.options.sweep;
  for (const DescriptorEntry& entry : experiment.descriptors)
    plan.descriptors.push_back(entry.label);
  plan.top_k = experiment.options.metrics.top_k;
  plan.train = train;
  plan.confidence = experiment.options.report.confidence;
  plan.bootstrap = experiment.options.report.bootstrap;
  plan.seed = experiment.options.seed;
  return plan;
}

nlohmann::json SummarySkeleton(const SummaryPlan& plan) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& values : SweepConditions(plan.sweep))
    for (const std::string& descriptor : plan.descriptors)
      rows.push_back({{"descriptor", descriptor},
                      {"condition", ConditionJson(plan.sweep, values)},
                      {"recognition_rate", nullptr},
                      {"pose_success_rate", nullptr}});
  return {{"experiment", plan.experiment}, {"rows", std::move(rows)}};
}

std::string TrialsCsv(const std::vector<TrialRow>& rows, const std::vector<SweepAxis>& sweep) {
  const ColumnNames& columns = Columns();
  Table table;
  table.header = columns.leading;
  for (const SweepAxis& axis : sweep) table.header.push_back(axis.key);
  table.header.insert(table.header.end(), columns.trailing.begin(), columns.trailing.end());
  std::set<std::string> named;
  for (const TrialRow& row : rows)
    for (const auto& extra : row.extras) named.insert(extra.first);
  const std::vector<std::string> extras(named.begin(), named.end());
  table.header.insert(table.header.end(), extras.begin(), extras.end());
  for (const TrialRow& row : rows) {
    std::vector<std::string> cells;
    CsvCells writer(extras, &cells);
    TrialRow::VisitColumns(row, writer);
    table.AddRow(std::move(cells));
  }
  return ToCsv(table);
}

std::vector<TrialRow> ReadTrialsCsv(const std::string& path, const std::vector<SweepAxis>& sweep) {
  const std::vector<std::vector<std::string>> cells = ParseCsv(ReadFile(path), path);
  const ColumnNames& columns = Columns();
  std::vector<std::string> expected = columns.leading;
  for (const SweepAxis& axis : sweep) expected.push_back(axis.key);
  expected.insert(expected.end(), columns.trailing.begin(), columns.trailing.end());
  if (cells.empty()) throw InputError(path + ": line 1: expected the header, found an empty file");
  for (size_t i = 0; i < expected.size(); ++i) {
    // The first column that differs, not two headers of 40 names: a file of another evalrun
    // version differs where a column was added.
    if (i < cells[0].size() && cells[0][i] == expected[i]) continue;
    throw InputError(fmt::format(
        "{}: line 1: column {}: expected \"{}\", found {} (trials.csv of this evalrun has the "
        "columns {}, then any named ones; a file of another version: re-run it)",
        path, i + 1, expected[i],
        i < cells[0].size() ? "\"" + cells[0][i] + "\"" : std::string("the end of the line"),
        fmt::join(expected, ",")));
  }
  const std::vector<std::string>& header = cells[0];
  const std::set<std::string> distinct(header.begin(), header.end());
  if (distinct.size() != header.size() || distinct.count(""))
    throw InputError(fmt::format("{}: line 1: expected distinct, non-empty column names, found {}",
                                 path, fmt::join(header, ",")));
  std::vector<SweepCells> sweep_cells(sweep.size());
  for (size_t a = 0; a < sweep.size(); ++a)
    for (const nlohmann::json& value : sweep[a].values)
      sweep_cells[a].emplace(SweepCell(value), &value);
  std::vector<TrialRow> rows;
  for (size_t line = 1; line < cells.size(); ++line) {
    if (cells[line].size() != header.size())
      throw InputError(fmt::format("{}: line {}: expected {} cells, found {}", path, line + 1,
                                   header.size(), cells[line].size()));
    TrialRow row;
    CsvParser parser(path, line + 1, header, cells[line], sweep_cells);
    TrialRow::VisitColumns(row, parser);
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json MakeSummary(const SummaryPlan& plan, const std::vector<TrialRow>& rows) {
  const std::vector<std::vector<nlohmann::json>> conditions = SweepConditions(plan.sweep);
  const size_t descriptor_count = plan.descriptors.size();
  const std::vector<std::vector<const TrialRow*>> groups = GroupTrials(plan, conditions, rows);
  nlohmann::json summary{
      {"experiment", plan.experiment},
      {"sweep", SweepJson(plan.sweep)},
      {"descriptors", plan.descriptors},
      {"top_k", plan.top_k},
      {"statistics",
       {{"confidence", plan.confidence}, {"bootstrap", plan.bootstrap}, {"seed", plan.seed}}},
      {"rows", nlohmann::json::array()}};
  std::vector<std::vector<TrialOutcome>> outcomes(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty()) continue;
    const size_t c = g / descriptor_count, d = g % descriptor_count;
    const RowIntervals intervals(
        plan, plan.descriptors[d] + " " + ConditionJson(plan.sweep, conditions[c]).dump());
    std::vector<TrialScore> scores;
    std::vector<double> inliers, render, preprocess, feature, match, pose;
    size_t rejected = 0, refine_failed = 0;
    // Localisation (rows that ran it: loc >= 0) and yaw within 30 degrees (the paper's
    // criterion) over the pose-scored trials.
    size_t localised = 0, located = 0, yaw_scored = 0, yaw_within_30 = 0, yaw_mirrored = 0;
    std::vector<double> winnr, winsz, integrity;
    // Verification against the truth: how many wrong predictions it withdrew (false positives
    // rejected) and how many right ones (true positives lost).
    size_t wrong = 0, wrong_rejected = 0, right = 0, right_rejected = 0;
    std::vector<double> render_scores, truth_distances;
    size_t correct_and_posed = 0;  // pose_success_rate_of_correct's part
    for (const TrialRow* row : groups[g]) {
      scores.push_back(row->Score());
      correct_and_posed += scores.back().correct && scores.back().pose_ok;
      if (row->status != TrialStatus::kFailed && !row->predicted_object.empty()) {
        const bool is_right = row->predicted_object == row->object;
        const bool withdrawn = row->status == TrialStatus::kRejected;
        (is_right ? right : wrong) += 1;
        (is_right ? right_rejected : wrong_rejected) += withdrawn ? 1 : 0;
      }
      if (!std::isnan(row->render_score)) render_scores.push_back(row->render_score);
      if (!std::isnan(row->truth_distance)) truth_distances.push_back(row->truth_distance);
      if (row->loc >= 0) {
        ++localised;
        if (row->loc == 1) {
          ++located;
          winnr.push_back(row->winnr);
          winsz.push_back(row->winsz);
          integrity.push_back(row->integrity);
        }
      }
      if (row->correct && row->status != TrialStatus::kFailed &&
          row->status != TrialStatus::kRejected && !std::isnan(row->yaw_err_deg)) {
        ++yaw_scored;
        yaw_within_30 += row->yaw_err_deg <= 30;
        yaw_mirrored += row->yaw_err_deg >= 150;
      }
      render.push_back(row->t_render_ms);
      preprocess.push_back(row->t_preprocess_ms);
      rejected += row->status == TrialStatus::kRejected;
      refine_failed += row->status == TrialStatus::kRefineFailed;
      if (!std::isnan(row->inlier_fraction)) inliers.push_back(row->inlier_fraction);
      // A failed trial's later stages did not run: their zeros would flatter the times.
      if (row->status == TrialStatus::kFailed) continue;
      feature.push_back(row->t_feature_ms);
      match.push_back(row->t_match_ms);
      pose.push_back(row->t_pose_ms);
    }
    outcomes[g] = Outcomes(groups[g], scores);
    const RowSummary s = AggregateTrials(scores, plan.top_k);
    nlohmann::json top_k = nlohmann::json::array();
    for (double rate : s.top_k_rates) top_k.push_back(Json(rate));
    const ErrorStats inlier_stats = Summarize(inliers);
    nlohmann::json row{
        {"descriptor", plan.descriptors[d]},
        {"condition", ConditionJson(plan.sweep, conditions[c])},
        {"n_trials", s.n_trials},
        {"n_failed", s.n_failed - rejected},
        {"n_rejected", rejected},
        {"n_refine_failed", refine_failed},
        {"n_correct", s.n_correct},
        {"n_pose_ok", s.n_pose_ok},
        {"recognition_rate", Json(s.recognition_rate)},
        {"pose_success_rate", Json(s.pose_success_rate)},
        {"pose_success_rate_of_correct", Json(s.pose_success_rate_of_correct)},
        {"top_k_rates", top_k},
        {"rot_err_deg", StatsJson(s.rot_err_deg, true)},
        {"trans_err_mm", StatsJson(s.trans_err_mm, true)},
        {"yaw_err_deg", StatsJson(s.yaw_err_deg, true)},
        {"yaw_within_30_rate", Share(yaw_within_30, yaw_scored)},
        // Front / back confusions (the CCH paper's mirror poses): within 30 degrees
        // of a half turn.
        {"yaw_mirror_rate", Share(yaw_mirrored, yaw_scored)},
        {"add_mm", StatsJson(s.add_mm, false)},
        {"adds_mm", StatsJson(s.adds_mm, false)},
        // The BOP Challenge's average recalls (BopAverageRecall).
        {"bop", {{"ar_mssd", Json(s.bop_ar_mssd)}, {"ar_mspd", Json(s.bop_ar_mspd)}}},
        {"inlier_fraction", StatsJson(inlier_stats, false)},
        {"time_ms",
         {{"render", TimeJson(render)},
          {"preprocess", TimeJson(preprocess)},
          {"feature", TimeJson(feature)},
          {"match", TimeJson(match)},
          {"pose", TimeJson(pose)}}}};
    intervals.AddTo(s, correct_and_posed, &row);
    row["yaw_within_30_rate_ci"] = intervals.Rate(yaw_within_30, yaw_scored);
    row["yaw_mirror_rate_ci"] = intervals.Rate(yaw_mirrored, yaw_scored);
    for (const auto& [stage, values] :
         {std::pair{"render", &render}, std::pair{"preprocess", &preprocess},
          std::pair{"feature", &feature}, std::pair{"match", &match}, std::pair{"pose", &pose}})
      intervals.AddBootstrap(*values, stage, &row["time_ms"][stage]);
    row["outcomes"] = EncodeOutcomes(outcomes[g]);
    if (!truth_distances.empty())
      row["truth_distance"] = StatsJson(Summarize(truth_distances), false);
    if (rejected > 0 || !render_scores.empty()) {
      row["verification"] = {
          {"wrong_predictions", wrong},
          {"false_positive_rejection_rate", Share(wrong_rejected, wrong)},
          {"false_positive_rejection_rate_ci", intervals.Rate(wrong_rejected, wrong)},
          {"right_predictions", right},
          {"true_positive_loss_rate", Share(right_rejected, right)},
          {"true_positive_loss_rate_ci", intervals.Rate(right_rejected, right)},
          {"render_score", StatsJson(Summarize(render_scores), false)}};
    }
    if (localised > 0) {
      auto mean = [](const std::vector<double>& v) {
        return nlohmann::json{
            {"mean", v.empty() ? nlohmann::json(nullptr) : Json(Summarize(v).mean)}};
      };
      row["localisation"] = {{"n", localised},
                             {"loc_rate", static_cast<double>(located) / localised},
                             {"loc_rate_ci", intervals.Rate(located, localised)},
                             {"winnr", mean(winnr)},
                             {"winsz", mean(winsz)},
                             {"int", mean(integrity)}};
    }
    if (g < plan.train.size()) {
      const TrainInfo& train = plan.train[g];
      row["train"] = {{"views", train.views},
                      {"failed_views", train.failed_views},
                      {"entries", train.entries},
                      {"seconds", train.seconds},
                      {"classifier_seconds", train.classifier_seconds},
                      {"from_cache", train.from_cache}};
    }
    summary["rows"].push_back(std::move(row));
  }
  if (nlohmann::json pairwise = PairwiseJson(plan, conditions, outcomes); !pairwise.empty())
    summary["pairwise"] = std::move(pairwise);
  return summary;
}

nlohmann::json MakeSummaryByObject(const SummaryPlan& plan, std::vector<TrialRow> rows) {
  SummaryPlan by_object = plan;
  SweepAxis axis;
  axis.key = "object";
  for (const TrialRow& row : rows)
    if (std::find(axis.values.begin(), axis.values.end(), nlohmann::json(row.object)) ==
        axis.values.end())
      axis.values.push_back(row.object);
  by_object.sweep.push_back(axis);
  by_object.train.clear();
  const size_t descriptors = plan.descriptors.size();
  for (size_t i = 0; i + descriptors <= plan.train.size(); i += descriptors)
    for (size_t o = 0; o < axis.values.size(); ++o)
      by_object.train.insert(by_object.train.end(), plan.train.begin() + i,
                             plan.train.begin() + i + descriptors);
  for (TrialRow& row : rows) row.condition.push_back(row.object);
  return MakeSummary(by_object, rows);
}

nlohmann::json MakeConfusion(const SummaryPlan& plan, const std::vector<TrialRow>& rows) {
  const std::vector<std::vector<nlohmann::json>> conditions = SweepConditions(plan.sweep);
  const std::vector<std::vector<const TrialRow*>> groups = GroupTrials(plan, conditions, rows);
  // True objects in order of first appearance, then the objects only predicted.
  std::vector<std::string> objects;
  std::map<std::string, size_t> object_index;
  // A scene without the dataset's objects is "none" true, and its right answer the "none"
  // column: one index past the objects, for rows and columns alike.
  const auto add = [&](const std::string& id) {
    if (!id.empty() && id != kNoObjectInScene && object_index.emplace(id, objects.size()).second)
      objects.push_back(id);
  };
  const auto index = [&](const std::string& id) {
    return id == kNoObjectInScene ? objects.size() : object_index.at(id);
  };
  for (const auto& group : groups)
    for (const TrialRow* row : group) add(row->object);
  for (const auto& group : groups)
    for (const TrialRow* row : group) add(row->predicted_object);
  nlohmann::json confusion = {{"experiment", plan.experiment},
                              {"sweep", SweepJson(plan.sweep)},
                              {"matrices", nlohmann::json::array()}};
  bool absent_scenes = false;
  for (const auto& group : groups)
    for (const TrialRow* row : group) absent_scenes |= row->object == kNoObjectInScene;
  const size_t descriptors = plan.descriptors.size();
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty()) continue;
    // A column per object, then "none"; a row per object, then "none" if a scene had none.
    std::vector<std::vector<size_t>> counts(objects.size() + (absent_scenes ? 1 : 0),
                                            std::vector<size_t>(objects.size() + 1, 0));
    for (const TrialRow* row : groups[g]) {
      const bool stands =
          row->status == TrialStatus::kOk || row->status == TrialStatus::kRefineFailed;
      const size_t predicted =
          stands && !row->predicted_object.empty() ? index(row->predicted_object) : objects.size();
      ++counts[index(row->object)][predicted];
    }
    confusion["matrices"].push_back(
        {{"descriptor", plan.descriptors[g % descriptors]},
         {"condition", ConditionJson(plan.sweep, conditions[g / descriptors])},
         {"objects", objects},
         {"counts", counts}});
  }
  return confusion;
}

SummaryPlan PlanFromSummary(const nlohmann::json& summary, const std::string& source) {
  CheckSummaryShape(summary, source);
  SummaryPlan plan;
  try {
    plan.experiment = summary.at("experiment").get<std::string>();
    for (const auto& axis : summary.at("sweep")) {
      SweepAxis a;
      a.key = axis.at("key").get<std::string>();
      a.values = axis.at("values").get<std::vector<nlohmann::json>>();
      if (axis.contains("also")) a.also = axis.at("also").get<std::vector<std::string>>();
      plan.sweep.push_back(std::move(a));
    }
    plan.descriptors = summary.at("descriptors").get<std::vector<std::string>>();
    plan.top_k = summary.at("top_k").get<int>();
    // Summaries written before intervals existed have no "statistics": the defaults.
    if (const auto statistics = summary.find("statistics"); statistics != summary.end()) {
      plan.confidence = statistics->value("confidence", plan.confidence);
      plan.bootstrap = statistics->value("bootstrap", plan.bootstrap);
      plan.seed = statistics->value("seed", plan.seed);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(
        fmt::format("{}: expected a summary.json written by evalrun ({})", source, e.what()));
  }
  if (!(plan.confidence >= 0.5 && plan.confidence <= 0.999))
    throw InputError(
        fmt::format("{}: statistics.confidence: expected a number in [0.5, 0.999], "
                    "found {}",
                    source, plan.confidence));
  if (plan.bootstrap < 0 || plan.bootstrap > 100000)
    throw InputError(
        fmt::format("{}: statistics.bootstrap: expected 0 to 100000 resamples, found {}", source,
                    plan.bootstrap));
  const std::vector<std::vector<nlohmann::json>> conditions = SweepConditions(plan.sweep);
  plan.train.resize(conditions.size() * plan.descriptors.size());
  // Indexed once: a scan of the conditions per row would be quadratic in them.
  std::map<nlohmann::json, size_t> condition_index;
  for (size_t c = 0; c < conditions.size(); ++c)
    condition_index.emplace(ConditionJson(plan.sweep, conditions[c]), c);
  for (const auto& row : summary.at("rows")) {
    if (!row.contains("train")) continue;
    const auto found = condition_index.find(row.at("condition"));
    if (found == condition_index.end()) continue;
    for (size_t d = 0; d < plan.descriptors.size(); ++d) {
      if (plan.descriptors[d] != row.at("descriptor")) continue;
      TrainInfo& info = plan.train[found->second * plan.descriptors.size() + d];
      const auto& train = row.at("train");
      info.views = train.value("views", size_t{0});
      info.failed_views = train.value("failed_views", size_t{0});
      info.entries = train.value("entries", size_t{0});
      info.seconds = train.value("seconds", 0.0);
      info.from_cache = train.value("from_cache", false);
    }
  }
  return plan;
}

void WriteRunFiles(const std::string& folder, const std::vector<TrialRow>& rows,
                   const std::vector<SweepAxis>& sweep, const nlohmann::json& summary, bool plots) {
  std::vector<TrialRow> trials, detections;
  for (const TrialRow& row : rows) (row.detection ? detections : trials).push_back(row);
  WriteFileAtomic(folder + "/trials.csv", TrialsCsv(trials, sweep));
  if (!detections.empty())
    WriteFileAtomic(folder + "/" + kDetectionsFile, TrialsCsv(detections, sweep));
  WriteFileAtomic(folder + "/summary.json", summary.dump(2) + "\n");
  WriteFileAtomic(folder + "/summary.md", SummaryReport(summary, TableFormat::kMarkdown));
  WriteFileAtomic(folder + "/summary.tex", SummaryReport(summary, TableFormat::kLatex));
  // A suite's plots against the severity would hold a line per corruption and pipeline: its
  // scores' curves replace them.
  const bool scored = WriteRobustnessFiles(folder, summary, plots);
  if (plots && !scored) {
    std::error_code ec;
    std::filesystem::create_directories(folder + "/plots", ec);
    WritePlots(summary, folder + "/plots");
  }
}

}  // namespace evalrun
