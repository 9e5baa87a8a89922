#include <gtest/gtest.h>

#include <string>

#include "report/robustness.h"
#include "report/table.h"
#include "util/error.h"

namespace evalrun {
namespace {

using nlohmann::json;

json Row(const std::string& descriptor, const std::string& name, int severity, double rate) {
  return {{"descriptor", descriptor},
          {"condition", {{kCorruptionNameKey, name}, {kCorruptionSeverityKey, severity}}},
          {"n_trials", 10},
          {"recognition_rate", rate},
          {"pose_success_rate", rate / 2}};
}

// esf: clean error 0.1; holes 0.2, 0.4; jpeg no loss (0.1, 0.1).
// x:   clean error 0;   holes 0.1, 0.2; jpeg 0.3, 0.5.
json Suite() {
  json summary = {{"experiment", "suite"},
                  {"descriptors", {"x", "esf"}},
                  {"sweep",
                   {{{"key", kCorruptionNameKey}, {"values", {"clean", "holes", "jpeg"}}},
                    {{"key", kCorruptionSeverityKey}, {"values", {1, 2}}}}},
                  {"rows", json::array()}};
  const std::map<std::string, std::map<std::string, std::vector<double>>> rates = {
      {"esf", {{"clean", {0.9, 0.9}}, {"holes", {0.8, 0.6}}, {"jpeg", {0.9, 0.9}}}},
      {"x", {{"clean", {1.0, 1.0}}, {"holes", {0.9, 0.8}}, {"jpeg", {0.7, 0.5}}}}};
  for (const auto& [descriptor, by_name] : rates)
    for (const auto& [name, values] : by_name)
      for (int s = 1; s <= 2; ++s)
        summary["rows"].push_back(Row(descriptor, name, s, values[static_cast<size_t>(s - 1)]));
  return summary;
}

const json& Scored(const json& robustness, const std::string& descriptor) {
  for (const json& row : robustness["metrics"][0]["rows"])
    if (row["descriptor"] == descriptor) return row;
  throw std::runtime_error("no row " + descriptor);
}

TEST(RobustnessTest, CorruptionErrorsAsImageNetCAndModelNetCDefineThem) {
  const json r = MakeRobustness(Suite(), "esf", "suite.json");
  EXPECT_EQ(r["reference"], "esf");
  EXPECT_EQ(r["metrics"][0]["metric"], "recognition_rate");
  const json& x = Scored(r, "x");
  EXPECT_NEAR(x["clean_error"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(x["corruptions"]["holes"]["ce"].get<double>(), 0.3 / 0.6, 1e-12);
  EXPECT_NEAR(x["corruptions"]["holes"]["rce"].get<double>(), 0.3 / 0.4, 1e-12);
  EXPECT_NEAR(x["corruptions"]["jpeg"]["ce"].get<double>(), 0.8 / 0.2, 1e-12);
  // ESF loses nothing under jpeg: nothing to normalise the loss by.
  EXPECT_TRUE(x["corruptions"]["jpeg"]["rce"].is_null());
  EXPECT_NEAR(x["mce"].get<double>(), (0.5 + 4.0) / 2, 1e-12);
  EXPECT_NEAR(x["rmce"].get<double>(), 0.75, 1e-12);
  EXPECT_EQ(x["n_ce"], 2);
  EXPECT_EQ(x["n_rce"], 1);
  EXPECT_NEAR(x["mean_error"].get<double>(), (0.1 + 0.2 + 0.3 + 0.5) / 4, 1e-12);
  EXPECT_NEAR(x["groups"]["depth sensor"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(x["groups"]["light and colour"].get<double>(), 4.0, 1e-12);
  const json& esf = Scored(r, "esf");
  EXPECT_NEAR(esf["mce"].get<double>(), 1.0, 1e-12);
  // Leaderboard order: lower mCE first, whatever the summary's order.
  EXPECT_EQ(r["metrics"][0]["rows"][0]["descriptor"], "esf");
  // Pose success is scored the same way from its own rates (half of recognition here).
  EXPECT_EQ(r["metrics"][1]["metric"], "pose_success_rate");
  // Another reference gives other scores: against x, esf's holes CE is 0.6 / 0.3.
  const json other = MakeRobustness(Suite(), "x", "suite.json");
  EXPECT_NEAR(Scored(other, "esf")["corruptions"]["holes"]["ce"].get<double>(), 2.0, 1e-12);
}

TEST(RobustnessTest, ErrorsNameTheSummaryAndWhatIsMissing) {
  const auto error = [](const json& summary, const std::string& reference) {
    try {
      MakeRobustness(summary, reference, "run/summary.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(Suite(), "vfh")
                .find("run/summary.json: reference: expected one of the run's "
                      "rows (x, esf), found \"vfh\""),
            std::string::npos);
  json cut = Suite();
  cut["rows"].erase(cut["rows"].begin() + 3);
  const std::string missing = error(cut, "esf");
  EXPECT_NE(missing.find("every condition of the suite needs scored trials"), std::string::npos)
      << missing;
  json plain = Suite();
  plain["sweep"] = json::array({{{"key", "perturb.depth_noise.sigma_mm"}, {"values", {0, 1}}}});
  EXPECT_FALSE(IsCorruptionSuite(plain));
  EXPECT_NE(error(plain, "esf").find("expected the corruption suite's axes"), std::string::npos);
  json no_clean = Suite();
  no_clean["sweep"][0]["values"] = {"holes", "jpeg"};
  EXPECT_NE(error(no_clean, "esf").find("expected a clean condition"), std::string::npos);
  json only_clean = Suite();
  only_clean["sweep"][1]["values"] = {0};
  EXPECT_NE(error(only_clean, "esf").find("at a severity of 1 or more"), std::string::npos);
  json twice = Suite();
  twice["sweep"][0]["values"] = {"clean", "holes", "holes"};
  EXPECT_NE(error(twice, "esf").find("expected distinct corruption names"), std::string::npos);
  json high = Suite();
  high["sweep"][1]["values"] = {1, 7};
  EXPECT_NE(error(high, "esf").find("distinct severities from 0 to 5, found 7"), std::string::npos);
  json shard = Suite();
  shard["shard"] = "1/2";
  EXPECT_NE(error(shard, "esf").find("shard: expected a whole run (1/1)"), std::string::npos);
  json odd = Suite();
  odd["experiment"] = 42;  // another program's summary: no crash
  EXPECT_EQ(MakeRobustness(odd, "esf", "s")["experiment"], "");
}

// Severities listed in any order plot in order, the clean error at 0.
TEST(RobustnessTest, CurvesRunAlongTheSeverity) {
  json summary = Suite();
  summary["sweep"][1]["values"] = {2, 1};
  const json r = MakeRobustness(summary, "esf", "s");
  const std::string svg = RobustnessPlots(r).front().second;
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  // x from 0 to 2: the tick labels hold "2" and not only "0".."1".
  EXPECT_NE(svg.find(">2</text>"), std::string::npos) << svg;
}

TEST(RobustnessTest, TablesInEveryFormatAndPlotsPerGroup) {
  const json r = MakeRobustness(Suite(), "esf", "suite.json");
  const std::string md = RobustnessTables(r, TableFormat::kMarkdown);
  EXPECT_NE(md.find("| rank | pipeline"), std::string::npos) << md;
  EXPECT_NE(md.find("esf = 100"), std::string::npos) << md;
  EXPECT_NE(md.find("**100.0**"), std::string::npos) << md;  // esf's mCE, the lowest
  EXPECT_NE(md.find("400.0"), std::string::npos) << md;      // x's jpeg CE
  const std::string latex = RobustnessTables(r, TableFormat::kLatex);
  EXPECT_NE(latex.find("\\begin{tabular}"), std::string::npos);
  const std::string csv = RobustnessTables(r, TableFormat::kCsv);
  const auto cells = ParseCsv(csv, "csv");
  EXPECT_EQ(cells[0][0], "metric");
  // 2 metrics x 2 descriptors x (all + 2 corruptions) rows after the header.
  EXPECT_EQ(cells.size(), 1u + 2 * 2 * 3);
  const auto plots = RobustnessPlots(r);
  ASSERT_EQ(plots.size(), 4u);  // 2 metrics x 2 groups
  EXPECT_EQ(plots[0].first, "robustness_recognition_rate_depth_sensor.svg");
  EXPECT_NE(plots[0].second.find("<svg"), std::string::npos);
  EXPECT_NE(plots[0].second.find(">x</text>"), std::string::npos);
}

}  // namespace
}  // namespace evalrun

namespace evalrun {
namespace {

// Rows with the BOP average recall of MSSD are scored on it too (1 - AR the error).
TEST(RobustnessTest, TheBopAverageRecallIsScoredWhereEveryRowHasIt) {
  json summary = Suite();
  for (json& row : summary["rows"]) row["bop"] = {{"ar_mssd", row["pose_success_rate"]}};
  const json r = MakeRobustness(summary, "esf", "s");
  ASSERT_EQ(r["metrics"].size(), 3u);
  EXPECT_EQ(r["metrics"][2]["metric"], "bop.ar_mssd");
  // AR equals pose success here, so the scores are the same.
  EXPECT_EQ(r["metrics"][2]["rows"], r["metrics"][1]["rows"]);
  EXPECT_EQ(RobustnessPlots(r).back().first, "robustness_bop_ar_mssd_light_and_colour.svg");
  summary["rows"][0]["bop"]["ar_mssd"] = nullptr;  // one row without: not scored
  EXPECT_EQ(MakeRobustness(summary, "esf", "s")["metrics"].size(), 2u);
}

}  // namespace
}  // namespace evalrun
