#include "report/check.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "dataset/expect_error.h"
#include "report/summary_fixture.h"

namespace evalrun {
namespace {

using nlohmann::json;
using testing::ExpectInputError;
using testing::OneAxisSummary;

const std::string kBaseline = "results/baselines/noise_test.json";

TEST(CheckTest, IdenticalBaselineHasNoRegressions) {
  const CheckResult result =
      CheckAgainstBaseline(OneAxisSummary(), OneAxisSummary(), kBaseline, {});
  EXPECT_TRUE(result.regressions.empty());
  EXPECT_TRUE(result.improvements.empty());
  EXPECT_EQ(result.table, "");
  EXPECT_EQ(result.compared, 12u);  // 6 rows × 2 rates
}

TEST(CheckTest, ADropBeyondToleranceIsOneRegression) {
  json baseline = OneAxisSummary();
  baseline["rows"][1]["recognition_rate"] = 0.95;  // run has 0.85
  const CheckResult result = CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {});
  ASSERT_EQ(result.regressions.size(), 1u);
  const RateChange& r = result.regressions[0];
  EXPECT_EQ(r.descriptor, "esf");
  EXPECT_EQ(r.condition, "sigma_mm=2");
  EXPECT_EQ(r.metric, "recognition_rate");
  EXPECT_DOUBLE_EQ(r.baseline, 0.95);
  EXPECT_DOUBLE_EQ(r.current, 0.85);
  for (const char* part :
       {"| esf ", "sigma_mm=2", "recognition_rate", "95.0%", "85.0%", "-10.0 pp"})
    EXPECT_NE(result.table.find(part), std::string::npos) << part << " in\n" << result.table;
}

TEST(CheckTest, WithinToleranceAndImprovementsPass) {
  json baseline = OneAxisSummary();
  baseline["rows"][0]["recognition_rate"] = 0.915;  // 0.9 now: 1.5 points down
  baseline["rows"][1]["recognition_rate"] = 0.87;   // 0.85 now: exactly the tolerance
  baseline["rows"][2]["pose_success_rate"] = 0.1;   // 0.2 now: better
  const CheckResult result = CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {});
  EXPECT_TRUE(result.regressions.empty());
  EXPECT_EQ(result.table, "");
  ASSERT_EQ(result.improvements.size(), 1u);
  EXPECT_EQ(result.improvements[0].metric, "pose_success_rate");
  // A tighter tolerance turns the first two into regressions.
  CheckOptions strict;
  strict.tolerance = 0.01;
  EXPECT_EQ(CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, strict).regressions.size(),
            2u);
  strict.tolerance = -1;
  ExpectInputError([&] { CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, strict); },
                   {"tolerance"});
}

TEST(CheckTest, NaNInTheRunFallsNaNInTheBaselineIsSkipped) {
  json current = OneAxisSummary();
  current["rows"][3]["pose_success_rate"] = nullptr;
  CheckResult result = CheckAgainstBaseline(current, OneAxisSummary(), kBaseline, {});
  ASSERT_EQ(result.regressions.size(), 1u);
  EXPECT_EQ(result.regressions[0].descriptor, "grsd");
  EXPECT_TRUE(std::isnan(result.regressions[0].current));
  EXPECT_NE(result.table.find("no scored trials"), std::string::npos);
  result = CheckAgainstBaseline(OneAxisSummary(), current, kBaseline, {});
  EXPECT_TRUE(result.regressions.empty());
  EXPECT_EQ(result.compared, 11u);
}

TEST(CheckTest, ConditionsMatchByValueInAnyRowOrder) {
  json baseline = OneAxisSummary();
  for (json& row : baseline["rows"])
    row["condition"]["perturb.depth_noise.sigma_mm"] =
        row["condition"]["perturb.depth_noise.sigma_mm"].get<double>();  // 2 written as 2.0
  std::swap(baseline["rows"][0], baseline["rows"][5]);
  EXPECT_TRUE(CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {}).regressions.empty());
}

TEST(CheckTest, RowsThatDoNotCorrespondAreInputErrors) {
  json current = OneAxisSummary();
  current["rows"].erase(1);
  ExpectInputError([&] { CheckAgainstBaseline(current, OneAxisSummary(), kBaseline, {}); },
                   {kBaseline + ": rows[1]: expected a row for descriptor \"esf\" condition "
                                "{\"perturb.depth_noise.sigma_mm\":2} in the run, found none"});
  json baseline = OneAxisSummary();
  baseline["rows"].erase(4);
  ExpectInputError([&] { CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {}); },
                   {kBaseline, "descriptor \"grsd\"", "rows[4] of the run", "found none"});
  baseline = OneAxisSummary();
  baseline["rows"].push_back(baseline["rows"][0]);
  ExpectInputError([&] { CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {}); },
                   {kBaseline, "rows[6]", "one row per descriptor and condition"});
}

TEST(CheckTest, MalformedBaselineIsInputError) {
  ExpectInputError([] { CheckAgainstBaseline(OneAxisSummary(), json::array(), kBaseline, {}); },
                   {kBaseline, "expected an object"});
  ExpectInputError(
      [] {
        CheckAgainstBaseline(OneAxisSummary(), json{{"experiment", "x"}}, kBaseline, {});
      },
      {kBaseline + ": rows: expected an array of rows, found none"});
  json baseline = OneAxisSummary();
  baseline["rows"][3].erase("condition");
  ExpectInputError([&] { CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {}); },
                   {kBaseline + ": rows[3].condition: expected an object, found none"});
  baseline = OneAxisSummary();
  baseline["rows"][2].erase("recognition_rate");
  ExpectInputError([&] { CheckAgainstBaseline(OneAxisSummary(), baseline, kBaseline, {}); },
                   {kBaseline + ": rows[2].recognition_rate: expected a number or null"});
}

TEST(LoadSummaryTest, ReadsAndRejectsWithTheFileName) {
  testing::ScratchFolder folder;
  const std::string good = folder.Path("summary.json");
  std::ofstream(good) << OneAxisSummary().dump(2);
  EXPECT_EQ(LoadSummary(good), OneAxisSummary());

  ExpectInputError([&] { LoadSummary(folder.Path("missing.json")); }, {"missing.json"});
  const std::string bad = folder.Path("bad.json");
  std::ofstream(bad) << "{\"rows\": [1, 2,]";
  ExpectInputError([&] { LoadSummary(bad); }, {bad + ": parse error at line 1", "syntax error"});
  const std::string no_rows = folder.Path("no_rows.json");
  std::ofstream(no_rows) << "{\"experiment\": \"x\"}";
  ExpectInputError([&] { LoadSummary(no_rows); }, {no_rows + ": rows: expected an array"});
}

}  // namespace
}  // namespace evalrun
