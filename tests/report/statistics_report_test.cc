// The statistics of summary.json (intervals, outcomes, pairwise tests) and how the tables, the
// CI check and the run comparison use them.
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "dataset/expect_error.h"
#include "report/check.h"
#include "report/compare.h"
#include "report/outcomes.h"
#include "report/run_report.h"
#include "report/summary_tables.h"
#include "stats/intervals.h"

namespace evalrun {
namespace {

using nlohmann::json;

SummaryPlan TwoRowPlan() {
  SummaryPlan plan;
  plan.experiment = "stats_test";
  SweepAxis axis;
  axis.key = "perturb.depth_noise.sigma_mm";
  axis.values = {0, 2};
  plan.sweep = {axis};
  plan.descriptors = {"a", "b"};
  plan.seed = 7;
  return plan;
}

TrialRow Trial(int64_t trial, const std::string& descriptor, int sigma, bool correct,
               double rot_err_deg) {
  TrialRow row;
  row.trial = trial;
  row.descriptor = descriptor;
  row.condition = {sigma};
  row.object = "obj";
  row.predicted_object = correct ? "obj" : "other";
  row.correct = correct;
  row.rank = correct ? 1 : 0;
  row.pose_ok = correct;
  if (correct) {
    row.rot_err_deg = rot_err_deg;
    row.trans_err_mm = 2 * rot_err_deg;
  }
  row.t_feature_ms = 1 + 0.1 * static_cast<double>(trial % 7);
  return row;
}

// 20 test cases per condition. Noise 0: "a" right on all 20, "b" on the first 10 (10 cases
// only "a" gets: McNemar p = 2 / 2^10). Noise 2: both right on the same 15.
std::vector<TrialRow> TwoRowTrials() {
  std::vector<TrialRow> rows;
  for (int64_t t = 0; t < 20; ++t) {
    rows.push_back(Trial(t, "a", 0, true, 1.0 + 0.25 * static_cast<double>(t)));
    rows.push_back(Trial(t, "b", 0, t < 10, 2.0 + 0.5 * static_cast<double>(t)));
  }
  for (int64_t t = 20; t < 40; ++t) {
    rows.push_back(Trial(t, "a", 2, t < 35, 3.0));
    rows.push_back(Trial(t, "b", 2, t < 35, 3.5));
  }
  return rows;
}

const json& Row(const json& summary, const std::string& descriptor, int sigma) {
  for (const json& row : summary["rows"])
    if (row["descriptor"] == descriptor && row["condition"].begin()->get<int>() == sigma)
      return row;
  throw std::runtime_error("no such row");
}

TEST(SummaryStatisticsTest, RatesCarryTheirWilsonIntervals) {
  const json summary = MakeSummary(TwoRowPlan(), TwoRowTrials());
  EXPECT_EQ(summary["statistics"]["confidence"], 0.95);
  EXPECT_EQ(summary["statistics"]["bootstrap"], 1000);
  const json& b0 = Row(summary, "b", 0);
  const Interval expected = WilsonInterval(10, 20, 0.95);
  ASSERT_TRUE(b0["recognition_rate_ci"].is_array());
  EXPECT_DOUBLE_EQ(b0["recognition_rate_ci"][0].get<double>(), expected.low);
  EXPECT_DOUBLE_EQ(b0["recognition_rate_ci"][1].get<double>(), expected.high);
  EXPECT_EQ(Row(summary, "a", 0)["recognition_rate_ci"][1], 1.0);
  ASSERT_EQ(b0["top_k_rates_ci"].size(), 1u);
  // The median rotation error of "b" (2.0 .. 6.5 over its 10 right trials) has a bootstrap
  // interval around it.
  const json& median_ci = b0["rot_err_deg"]["median_ci"];
  ASSERT_TRUE(median_ci.is_array());
  const double median = b0["rot_err_deg"]["median"];
  EXPECT_LE(median_ci[0].get<double>(), median);
  EXPECT_GE(median_ci[1].get<double>(), median);
  EXPECT_LT(median_ci[1].get<double>() - median_ci[0].get<double>(), 4.5);
  EXPECT_TRUE(b0["time_ms"]["feature"]["mean_ci"].is_array());
}

TEST(SummaryStatisticsTest, TheOrderTrialsArriveInChangesNothing) {
  // Threads, shards and resumes deliver trials in other orders: the summary is the same.
  std::vector<TrialRow> shuffled = TwoRowTrials();
  std::mt19937 rng(3);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  EXPECT_EQ(MakeSummary(TwoRowPlan(), shuffled).dump(),
            MakeSummary(TwoRowPlan(), TwoRowTrials()).dump());
  // Another seed draws other resamples (the rates' intervals stay).
  SummaryPlan other = TwoRowPlan();
  other.seed = 8;
  EXPECT_NE(MakeSummary(other, TwoRowTrials())["rows"][0]["rot_err_deg"]["median_ci"],
            MakeSummary(TwoRowPlan(), TwoRowTrials())["rows"][0]["rot_err_deg"]["median_ci"]);
}

TEST(SummaryStatisticsTest, OutcomesRoundTrip) {
  const json summary = MakeSummary(TwoRowPlan(), TwoRowTrials());
  const json& b0 = Row(summary, "b", 0);
  EXPECT_EQ(b0["outcomes"]["trials"], json::parse("[[0, 19]]"));
  EXPECT_EQ(b0["outcomes"]["correct"], "ffc00");  // the first 10 of 20
  const auto decoded = DecodeOutcomes(b0, "x.json");
  ASSERT_TRUE(decoded.has_value());
  ASSERT_EQ(decoded->size(), 20u);
  for (size_t i = 0; i < 20; ++i) {
    EXPECT_EQ((*decoded)[i].trial, static_cast<int64_t>(i));
    EXPECT_EQ((*decoded)[i].correct, i < 10);
  }
  EXPECT_FALSE(DecodeOutcomes(json{{"descriptor", "a"}}, "x.json").has_value());
}

TEST(SummaryStatisticsTest, MalformedOutcomesAreOneLineErrors) {
  const auto with = [](json outcomes) {
    return json{{"descriptor", "a"}, {"condition", json::object()}, {"outcomes", outcomes}};
  };
  for (
      const json& bad :
      {json::parse(R"({"trials": [[0, 3]], "correct": "f", "pose_ok": "ff"})"),
       json::parse(R"({"trials": [[5, 3]], "correct": "", "pose_ok": ""})"),
       json::parse(R"({"trials": [[0, 3], [2, 5]], "correct": "ff", "pose_ok": "ff"})"),
       json::parse(R"({"trials": [[0, 99999999999]], "correct": "", "pose_ok": ""})"),
       json::parse(R"({"trials": [[0, 3]], "correct": "z", "pose_ok": "f"})"),
       json::parse(R"({"trials": 3, "correct": "f", "pose_ok": "f"})"),
       // Ranges whose length would overflow, or that start below the plan's first trial.
       json::parse(
           R"({"trials": [[-9223372036854775808, 9223372036854775807]], "correct": "", "pose_ok": ""})"),
       json::parse(R"({"trials": [[-4, -1]], "correct": "f", "pose_ok": "f"})")})
    testing::ExpectInputError([&] { DecodeOutcomes(with(bad), "base.json"); },
                              {"base.json: row a {}: outcomes: expected"});
}

TEST(SummaryStatisticsTest, RowsTheSummaryCannotPlaceAreOneLineErrors) {
  // From an edited trials.csv: an unknown descriptor, or one trial twice.
  std::vector<TrialRow> unknown = TwoRowTrials();
  unknown[3].descriptor = "zzz";
  testing::ExpectInputError([&] { MakeSummary(TwoRowPlan(), unknown); },
                            {"trials.csv: trial 1", "\"zzz\""});
  std::vector<TrialRow> twice = TwoRowTrials();
  twice.push_back(twice[0]);
  testing::ExpectInputError([&] { MakeSummary(TwoRowPlan(), twice); },
                            {"trials.csv: trial 0", "one row per trial and descriptor"});
}

TEST(SummaryStatisticsTest, PairwiseMcNemarWithHolm) {
  const json summary = MakeSummary(TwoRowPlan(), TwoRowTrials());
  ASSERT_TRUE(summary.contains("pairwise"));
  ASSERT_EQ(summary["pairwise"].size(), 4u);  // 2 conditions x 2 rates
  const json& noise0 = summary["pairwise"][0];
  EXPECT_EQ(noise0["metric"], "recognition_rate");
  const json& pair = noise0["pairs"][0];
  EXPECT_EQ(pair["first"], "a");
  EXPECT_EQ(pair["second"], "b");
  EXPECT_EQ(pair["n"], 20);
  EXPECT_EQ(pair["first_only"], 10);
  EXPECT_EQ(pair["second_only"], 0);
  EXPECT_NEAR(pair["p"].get<double>(), 2.0 / 1024.0, 1e-12);
  EXPECT_NEAR(pair["p_holm"].get<double>(), 2.0 / 1024.0, 1e-12);  // one pair: no correction
  EXPECT_EQ(summary["pairwise"][2]["pairs"][0]["p"], 1.0);         // noise 2: the same 15 right
}

TEST(SummaryStatisticsTest, TablesMarkSignificanceAndShowTiesAsTies) {
  const json summary = MakeSummary(TwoRowPlan(), TwoRowTrials());
  const std::string table = SummaryTable(summary, TableFormat::kMarkdown);
  // Noise 0: "a" (100 %) beats "b" (50 %) significantly: bold with a dagger, and a footnote.
  EXPECT_NE(table.find("**100.0**† ±"), std::string::npos) << table;
  EXPECT_NE(table.find("sigma_mm=0: a over the runner-up b, p = 0.002"), std::string::npos)
      << table;
  // Noise 2: 75 % both, a tie: both bold, no dagger.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 6) << table;
  EXPECT_NE(table.find("**75.0** ±"), std::string::npos) << table;
  EXPECT_EQ(table.find("**75.0**†"), std::string::npos) << table;
}

TEST(SummaryStatisticsTest, NotSignificantMeansBothBold) {
  // 12 of 20 against 10 of 20 on different cases: 4 discordant (3:1 ... ) is no evidence.
  std::vector<TrialRow> rows;
  for (int64_t t = 0; t < 20; ++t) {
    rows.push_back(Trial(t, "a", 0, t < 12, 1.0));
    rows.push_back(Trial(t, "b", 0, t < 9 || t == 15, 1.0));
  }
  SummaryPlan plan = TwoRowPlan();
  plan.sweep[0].values = {0};
  const std::string table = SummaryTable(MakeSummary(plan, rows), TableFormat::kMarkdown,
                                         "recognition_rate", {IntervalStyle::kNone});
  EXPECT_NE(table.find("**60.0** |"), std::string::npos) << table;
  EXPECT_NE(table.find("**50.0** |"), std::string::npos) << table;
  EXPECT_EQ(table.find("†"), std::string::npos) << table;
}

TEST(SummaryStatisticsTest, IntervalStyles) {
  json summary = MakeSummary(TwoRowPlan(), TwoRowTrials());
  const Interval b0 = WilsonInterval(10, 20, 0.95);
  const double pm = 100 * std::max(0.5 - b0.low, b0.high - 0.5);
  const std::string plus_minus = SummaryTable(summary, TableFormat::kMarkdown);
  EXPECT_NE(plus_minus.find(fmt::format("50.0 ±{:.1f}", pm)), std::string::npos) << plus_minus;
  const std::string bounds =
      SummaryTable(summary, TableFormat::kMarkdown, "recognition_rate", {IntervalStyle::kBounds});
  EXPECT_NE(bounds.find(fmt::format("50.0 [{:.1f}, {:.1f}]", 100 * b0.low, 100 * b0.high)),
            std::string::npos)
      << bounds;
  const std::string latex = SummaryTable(summary, TableFormat::kLatex);
  EXPECT_NE(latex.find("50.0 $\\pm$ "), std::string::npos) << latex;
  EXPECT_NE(latex.find("\\textbf{100.0}$^\\dagger$"), std::string::npos) << latex;
  testing::ExpectInputError([] { ParseIntervalStyle("sd"); },
                            {"intervals: expected pm|bounds|none, found \"sd\""});
  // The long CSV carries the bounds.
  const std::string csv = SummaryReport(summary, TableFormat::kCsv);
  EXPECT_NE(csv.find("recognition_rate_low,recognition_rate_high"), std::string::npos);
}

TEST(SummaryStatisticsTest, PairwiseTablesPrintTheMatrix) {
  const json summary = MakeSummary(TwoRowPlan(), TwoRowTrials());
  const std::string md = PairwiseTables(summary, TableFormat::kMarkdown);
  EXPECT_NE(md.find("pairwise recognition_rate, sigma_mm=0"), std::string::npos) << md;
  EXPECT_NE(md.find("**0.002** (10:0)"), std::string::npos) << md;
  EXPECT_NE(md.find("**0.002** (0:10)"), std::string::npos) << md;
  const std::string csv = PairwiseTables(summary, TableFormat::kCsv);
  EXPECT_NE(csv.find("perturb.depth_noise.sigma_mm,metric,first,second,n,both,first_only"),
            std::string::npos)
      << csv;
}

TEST(SummaryStatisticsTest, CheckGivesThePairedTestOfWhatFell) {
  // The baseline: "b" as good as "a" at noise 0; the run lost 10 of its cases.
  std::vector<TrialRow> before = TwoRowTrials();
  for (TrialRow& row : before)
    if (row.descriptor == "b" && row.condition[0] == 0) row = Trial(row.trial, "b", 0, true, 2.0);
  const json baseline = MakeSummary(TwoRowPlan(), before);
  const json run = MakeSummary(TwoRowPlan(), TwoRowTrials());
  const CheckResult result = CheckAgainstBaseline(run, baseline, "base.json", {});
  ASSERT_EQ(result.regressions.size(), 2u);  // recognition and pose success of b at noise 0
  const RateChange& fell = result.regressions[0];
  EXPECT_TRUE(fell.paired);
  EXPECT_NEAR(fell.p, 2.0 / 1024.0, 1e-12);
  EXPECT_LT(fell.change.high, 0);
  EXPECT_GT(fell.change.low, -0.75);
  EXPECT_NE(result.table.find("McNemar p"), std::string::npos) << result.table;
  EXPECT_NE(result.table.find("0.002"), std::string::npos) << result.table;
  // Without outcomes (an old baseline) the interval is the unpaired one and p is not given.
  json old = baseline;
  for (json& row : old["rows"]) row.erase("outcomes");
  const CheckResult unpaired = CheckAgainstBaseline(run, old, "base.json", {});
  EXPECT_FALSE(unpaired.regressions[0].paired);
  EXPECT_LT(unpaired.regressions[0].change.high, 0);
  EXPECT_NE(unpaired.table.find("unpaired"), std::string::npos);

  const std::string xml = CheckJUnitXml(result, "stats<test>", "base.json", 0.02);
  EXPECT_NE(xml.find("tests=\"8\" failures=\"2\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("stats&lt;test&gt;"), std::string::npos) << xml;
  EXPECT_EQ(std::count(xml.begin(), xml.end(), '\n'), 3 + 8 * 3) << xml;
  const std::string md = CheckMarkdown(result, "base.json", 0.02);
  EXPECT_NE(md.find("evalrun check FAILED"), std::string::npos) << md;
  EXPECT_NE(md.find("2 of 8 rates"), std::string::npos) << md;
}

TEST(SummaryStatisticsTest, CompareGivesTheChangeWithItsInterval) {
  std::vector<TrialRow> before = TwoRowTrials();
  for (TrialRow& row : before)
    if (row.descriptor == "b" && row.condition[0] == 0) row = Trial(row.trial, "b", 0, true, 2.0);
  const std::string table =
      CompareTable(MakeSummary(TwoRowPlan(), before), MakeSummary(TwoRowPlan(), TwoRowTrials()),
                   TableFormat::kMarkdown);
  EXPECT_NE(table.find("**50.0 (-50.0 ["), std::string::npos) << table;
  EXPECT_NE(table.find("], p 0.002)**"), std::string::npos) << table;
  // Unchanged cells: an interval around 0, not bold.
  EXPECT_NE(table.find("100.0 (+0.0 ["), std::string::npos) << table;
}

TEST(SummaryStatisticsTest, PlanFromSummaryKeepsTheStatistics) {
  SummaryPlan plan = TwoRowPlan();
  plan.confidence = 0.9;
  plan.bootstrap = 200;
  const json summary = MakeSummary(plan, TwoRowTrials());
  const SummaryPlan back = PlanFromSummary(summary, "s.json");
  EXPECT_EQ(back.confidence, 0.9);
  EXPECT_EQ(back.bootstrap, 200);
  EXPECT_EQ(back.seed, 7u);
  json bad = summary;
  bad["statistics"]["confidence"] = 3;
  testing::ExpectInputError([&] { PlanFromSummary(bad, "s.json"); },
                            {"s.json: statistics.confidence: expected a number in [0.5, 0.999]"});
}

}  // namespace
}  // namespace evalrun
