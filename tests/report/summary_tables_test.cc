#include "report/summary_tables.h"

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dataset/expect_error.h"
#include "report/run_report.h"
#include "report/summary_fixture.h"

namespace evalrun {
namespace {

using nlohmann::json;
using testing::ExpectInputError;
using testing::OneAxisSummary;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) cells.push_back(cell);
  if (!line.empty() && line.back() == sep) cells.push_back("");
  return cells;
}

TEST(SummaryTableTest, MarkdownRecognitionRateExactText) {
  // Higher is better: 90.0 and 60.0 win alone, the 85.0 tie is bold twice.
  EXPECT_EQ(SummaryTable(OneAxisSummary(), TableFormat::kMarkdown),
            "| descriptor | sigma_mm=0 | sigma_mm=2 | sigma_mm=4 |\n"
            "| ---------- | ---------: | ---------: | ---------: |\n"
            "| esf        |   **90.0** |   **85.0** |       50.0 |\n"
            "| grsd       |       80.0 |   **85.0** |   **60.0** |\n");
}

TEST(SummaryTableTest, MarkdownErrorsLowerIsBetterAndNaNIsDash) {
  // Median rotation error by default; esf has no scored trials at sigma 4 (null).
  EXPECT_EQ(SummaryTable(OneAxisSummary(), TableFormat::kMarkdown, "rot_err_deg"),
            "| descriptor | sigma_mm=0 | sigma_mm=2 | sigma_mm=4 |\n"
            "| ---------- | ---------: | ---------: | ---------: |\n"
            "| esf        |    **2.0** |        3.0 |          \xE2\x80\x93 |\n"
            "| grsd       |        2.5 |    **1.0** |    **8.0** |\n");
  // ToMarkdown pads by bytes: the 3-byte dash leaves its row two columns short in a terminal.
}

TEST(SummaryTableTest, StatisticSelectableAndTimesInMs) {
  const std::string mean =
      SummaryTable(OneAxisSummary(), TableFormat::kMarkdown, "rot_err_deg.mean");
  EXPECT_NE(mean.find("3.1"), std::string::npos);
  EXPECT_EQ(mean.find("2.5"), std::string::npos);
  // All means tie at 3.1: every cell bold.
  EXPECT_EQ(Lines(mean)[2], "| esf        |    **3.1** |    **3.1** |    **3.1** |");
  const std::string feature =
      SummaryTable(OneAxisSummary(), TableFormat::kMarkdown, "time_ms.feature");
  EXPECT_EQ(Lines(feature)[3], "| grsd       |   **3.00** |   **3.00** |   **3.00** |");
  EXPECT_EQ(ParseMetric("time_ms.feature").name, "time_ms.feature.median");
  EXPECT_EQ(ParseMetric("add_mm").path, (std::vector<std::string>{"add_mm", "median"}));
  EXPECT_TRUE(ParseMetric("pose_success_rate").higher_is_better);
  EXPECT_FALSE(ParseMetric("trans_err_mm.rmse").higher_is_better);
}

TEST(SummaryTableTest, UnknownMetricAndFormatListTheChoices) {
  ExpectInputError([] { SummaryTable(OneAxisSummary(), TableFormat::kMarkdown, "speed"); },
                   {"metric", "recognition_rate", "time_ms", "\"speed\""});
  ExpectInputError([] { ParseMetric("add_mm.rmse"); }, {"add_mm[.mean|.median]"});
  ExpectInputError([] { ParseTableFormat("docx"); }, {"md|latex|csv|html", "\"docx\""});
  EXPECT_EQ(ParseTableFormat("md"), TableFormat::kMarkdown);
  EXPECT_EQ(ParseTableFormat("latex"), TableFormat::kLatex);
  EXPECT_EQ(ParseTableFormat("csv"), TableFormat::kCsv);
  EXPECT_EQ(ParseTableFormat("html"), TableFormat::kHtml);
}

TEST(SummaryTableTest, LatexHasBooktabsEscapesAndBold) {
  json summary = OneAxisSummary();
  summary["descriptors"] = {"esf", "grsd_rgb"};
  for (json& row : summary["rows"])
    if (row["descriptor"] == "grsd") row["descriptor"] = "grsd_rgb";
  const std::string tex = SummaryTable(summary, TableFormat::kLatex, "rot_err_deg");
  EXPECT_EQ(tex.rfind("% evalrun: experiment noise_test, metric rot_err_deg.median", 0), 0u) << tex;
  for (const char* part : {"\\begin{tabular}{lrrr}\n\\toprule\n",
                           "descriptor & sigma\\_mm=0 & sigma\\_mm=2 & "
                           "sigma\\_mm=4 \\\\\n\\midrule\n",
                           "esf & \\textbf{2.0} & 3.0 & -- \\\\\n",
                           "grsd\\_rgb & 2.5 & \\textbf{1.0} & \\textbf{8.0} \\\\\n",
                           "\\bottomrule\n\\end{tabular}\n"})
    EXPECT_NE(tex.find(part), std::string::npos) << "missing " << part << " in\n" << tex;
  // Nothing unescaped outside the comment line.
  const std::string body = tex.substr(tex.find('\n') + 1);
  for (size_t at = body.find('_'); at != std::string::npos; at = body.find('_', at + 1))
    EXPECT_EQ(body[at - 1], '\\') << body;
}

TEST(SummaryTableTest, CsvParsesBackToTheStoredNumbers) {
  const json summary = OneAxisSummary();
  for (const std::string metric : {"recognition_rate", "rot_err_deg"}) {
    const std::vector<std::string> lines = Lines(SummaryTable(summary, TableFormat::kCsv, metric));
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0], "descriptor,sigma_mm=0,sigma_mm=2,sigma_mm=4");
    const MetricInfo info = ParseMetric(metric);
    for (size_t d = 0; d < 2; ++d) {
      const std::vector<std::string> cells = Split(lines[d + 1], ',');
      ASSERT_EQ(cells.size(), 4u) << lines[d + 1];
      EXPECT_EQ(cells[0], d == 0 ? "esf" : "grsd");
      EXPECT_EQ(cells[0].find('*'), std::string::npos);
      for (size_t c = 0; c < 3; ++c) {
        const double stored = MetricValue(summary["rows"][d * 3 + c], info);
        if (std::isnan(stored))
          EXPECT_EQ(cells[c + 1], "");
        else
          EXPECT_EQ(std::stod(cells[c + 1]), stored);
      }
    }
  }
}

TEST(SummaryTableTest, TwoAxesGiveEveryCombinationLastAxisFastest) {
  json summary = {{"experiment", "grid"},
                  {"sweep",
                   {{{"key", "perturb.depth_noise.sigma_mm"}, {"values", {0, 2}}},
                    {{"key", "perturb.occlusion.fraction"}, {"values", {0.1, 0.2, 0.3}}}}},
                  {"descriptors", {"esf"}},
                  {"rows", json::array()}};
  for (int sigma : {0, 2})
    for (double fraction : {0.1, 0.2, 0.3})
      summary["rows"].push_back(
          {{"descriptor", "esf"},
           {"condition",
            {{"perturb.depth_noise.sigma_mm", sigma}, {"perturb.occlusion.fraction", fraction}}},
           {"recognition_rate", sigma / 10.0 + fraction}});
  const std::vector<SummaryColumn> columns = SummaryColumns(summary);
  ASSERT_EQ(columns.size(), 6u);
  const std::vector<std::string> expected = {
      "sigma_mm=0, fraction=0.1", "sigma_mm=0, fraction=0.2", "sigma_mm=0, fraction=0.3",
      "sigma_mm=2, fraction=0.1", "sigma_mm=2, fraction=0.2", "sigma_mm=2, fraction=0.3"};
  for (size_t c = 0; c < 6; ++c) EXPECT_EQ(columns[c].label, expected[c]);
  TableOptions columns_layout;
  columns_layout.layout = TableLayout::kColumns;
  const std::vector<std::string> lines =
      Lines(SummaryTable(summary, TableFormat::kMarkdown, "recognition_rate", columns_layout));
  std::vector<std::string> header = Split(lines[0], '|');
  ASSERT_EQ(header.size(), 9u);  // "" before the first bar, descriptor, 6 columns, "" after
  for (size_t c = 0; c < 6; ++c) EXPECT_NE(header[c + 2].find(expected[c]), std::string::npos);
  // A single descriptor: nothing to win against, so nothing bold; values in grid order.
  EXPECT_EQ(lines[2].find("**"), std::string::npos);
  std::vector<std::string> cells = Split(lines[2], '|');
  EXPECT_NE(cells[2].find("10.0"), std::string::npos);
  EXPECT_NE(cells[4].find("30.0"), std::string::npos);
  EXPECT_NE(cells[5].find("30.0"), std::string::npos);  // sigma 2 (0.2) + fraction 0.1
  EXPECT_NE(cells[7].find("50.0"), std::string::npos);

  // By default two axes read as a grid: per descriptor, the first axis as rows, the second as
  // columns.
  const std::vector<std::string> grid = Lines(SummaryTable(summary, TableFormat::kMarkdown));
  ASSERT_GE(grid.size(), 6u);
  EXPECT_EQ(grid[0], "**esf**");
  const std::vector<std::string> grid_header = Split(grid[2], '|');
  ASSERT_EQ(grid_header.size(), 6u);  // "", sigma_mm, 3 fractions, ""
  EXPECT_NE(grid_header[1].find("sigma_mm"), std::string::npos);
  EXPECT_NE(grid_header[2].find("fraction=0.1"), std::string::npos);
  const std::vector<std::string> second = Split(grid[5], '|');  // sigma 2
  EXPECT_NE(second[1].find("2"), std::string::npos);
  EXPECT_NE(second[2].find("30.0"), std::string::npos);
  EXPECT_NE(second[4].find("50.0"), std::string::npos);
  ExpectInputError([] { ParseTableLayout("rows"); }, {"layout: expected auto|columns|grid"});
}

TEST(SummaryTableTest, NoSweepIsOneColumnAllAndMissingRowsAreDashes) {
  json summary = OneAxisSummary();
  summary["sweep"] = json::array();
  json rows = json::array();
  json esf = summary["rows"][0];
  esf["condition"] = json::object();
  rows.push_back(esf);
  summary["rows"] = rows;  // grsd listed in "descriptors" but has no row
  EXPECT_EQ(SummaryTable(summary, TableFormat::kMarkdown),
            "| descriptor |      all |\n"
            "| ---------- | -------: |\n"
            "| esf        | **90.0** |\n"
            "| grsd       |        \xE2\x80\x93 |\n");
  EXPECT_EQ(ConditionLabel(json::object()), "all");
}

TEST(SummaryTableTest, ConditionsMatchNumbersByValueAndLabelsDisambiguate) {
  json summary = OneAxisSummary();
  summary["rows"][1]["condition"]["perturb.depth_noise.sigma_mm"] = 2.0;  // float in the file
  EXPECT_NE(Lines(SummaryTable(summary, TableFormat::kMarkdown))[2].find("**85.0**"),
            std::string::npos);
  EXPECT_EQ(AxisNames({"a.sigma", "b.sigma", "c.x"}),
            (std::vector<std::string>{"a.sigma", "b.sigma", "x"}));
  EXPECT_EQ(ConditionLabel({{"z.model", "mug"}, {"a.on", true}, {"k.s", 0.25}}, {"z.model"}),
            "model=mug, on=true, s=0.25");
}

TEST(SummaryTableTest, MalformedSummaryIsInputError) {
  ExpectInputError([] { SummaryTable(json::array(), TableFormat::kMarkdown); },
                   {"summary", "expected an object"});
  json summary = OneAxisSummary();
  summary["rows"][2].erase("descriptor");
  ExpectInputError([&] { SummaryTable(summary, TableFormat::kMarkdown); },
                   {"summary: rows[2].descriptor: expected a string, found none"});
  summary = OneAxisSummary();
  summary["rows"][0]["recognition_rate"] = "high";
  ExpectInputError([&] { SummaryTable(summary, TableFormat::kMarkdown); },
                   {"recognition_rate", "expected a number or null", "\"high\""});
}

TEST(SummaryReportTest, MarkdownHasEveryTableAndTiming) {
  const std::string md = SummaryReport(OneAxisSummary(), TableFormat::kMarkdown);
  EXPECT_EQ(md.rfind("# noise_test", 0), 0u);
  size_t at = 0;
  for (const char* heading : {"## Recognition rate (%)", "## Pose success rate (%)",
                              "## Median rotation error (deg)", "## Median translation error (mm)",
                              "## Median feature time (ms)", "## Training and timing"}) {
    const size_t found = md.find(heading, at);
    EXPECT_NE(found, std::string::npos) << heading;
    at = found == std::string::npos ? at : found;
  }
  // esf: 3 conditions × 40 trials, 1 failure each, 840 views, medians 8 / 1 / 2 ms.
  EXPECT_NE(md.find("| esf        |    120 |      3 |         840 | **12.5** |       8.00 |"),
            std::string::npos)
      << md;
}

TEST(SummaryReportTest, LatexHasFloatsAndCsvIsLongForm) {
  const std::string tex = SummaryReport(OneAxisSummary(), TableFormat::kLatex);
  EXPECT_NE(tex.find("booktabs"), std::string::npos);
  size_t tables = 0;
  for (size_t at = tex.find("\\begin{table}"); at != std::string::npos;
       at = tex.find("\\begin{table}", at + 1))
    ++tables;
  EXPECT_EQ(tables, 6u);
  EXPECT_NE(tex.find("\\label{tab:noise_test-recognition_rate}"), std::string::npos);
  EXPECT_NE(tex.find("\\caption{noise\\_test: recognition rate (\\%)"), std::string::npos) << tex;

  const std::vector<std::string> lines = Lines(SummaryReport(OneAxisSummary(), TableFormat::kCsv));
  ASSERT_EQ(lines.size(), 7u);  // header + 2 descriptors × 3 conditions
  const std::vector<std::string> header = Split(lines[0], ',');
  EXPECT_EQ(header[0], "descriptor");
  EXPECT_EQ(header[1], "perturb.depth_noise.sigma_mm");
  EXPECT_EQ(header[4], "recognition_rate");
  const std::vector<std::string> esf4 = Split(lines[3], ',');
  EXPECT_EQ(esf4[1], "4");
  EXPECT_EQ(esf4[4], "0.5");
  EXPECT_EQ(esf4[7], "");  // rot_err_deg median: null
}

}  // namespace
}  // namespace evalrun

namespace evalrun {
namespace {

TrialRow Trial(const std::string& descriptor, double sigma, const std::string& object,
               const std::string& predicted, TrialStatus status = TrialStatus::kOk) {
  TrialRow row;
  row.descriptor = descriptor;
  row.condition = {sigma};
  row.object = object;
  row.predicted_object = predicted;
  row.status = status;
  return row;
}

// `evalrun report --confusion`: counts per (pipeline, condition), "none" for trials without a
// standing prediction, scene detection rows left out.
TEST(ConfusionTest, CountsWhatEachObjectWasTakenFor) {
  SummaryPlan plan;
  plan.experiment = "conf";
  plan.descriptors = {"esf", "vcsh"};
  SweepAxis axis;
  axis.key = "perturb.depth_noise.sigma_mm";
  axis.values = {0, 2};
  plan.sweep = {axis};
  TrialRow detection = Trial("esf", 0, "cup", "lid");
  detection.detection = true;
  const std::vector<TrialRow> rows = {
      Trial("esf", 0, "cup", "cup"), Trial("esf", 0, "cup", "lid"), Trial("esf", 0, "box", "cup"),
      Trial("esf", 0, "box", "box", TrialStatus::kRejected), Trial("vcsh", 2, "box", "box"),
      detection,
      // A scene without ground truth: nothing to score (its empty object indexed past the end).
      Trial("esf", 0, "", "cup", TrialStatus::kUnscored)};
  const nlohmann::json confusion = MakeConfusion(plan, rows);
  ASSERT_EQ(confusion["matrices"].size(), 2u);  // conditions without trials are left out
  const nlohmann::json& esf = confusion["matrices"][0];
  EXPECT_EQ(esf["descriptor"], "esf");
  EXPECT_EQ(esf["objects"], nlohmann::json({"cup", "box", "lid"}));
  // Rows: cup, box, lid; columns: cup, box, lid, none.
  EXPECT_EQ(esf["counts"], nlohmann::json({{1, 0, 1, 0}, {1, 0, 0, 1}, {0, 0, 0, 0}}));
  EXPECT_EQ(confusion["matrices"][1]["condition"]["perturb.depth_noise.sigma_mm"], 2);

  const std::string csv = ConfusionTables(confusion, TableFormat::kCsv);
  EXPECT_NE(csv.find("descriptor,perturb.depth_noise.sigma_mm,true_object,predicted_object,count"),
            std::string::npos);
  EXPECT_NE(csv.find("esf,0,box,none,1"), std::string::npos) << csv;
  EXPECT_NE(csv.find("vcsh,2,box,box,1"), std::string::npos) << csv;
  const std::string markdown = ConfusionTables(confusion, TableFormat::kMarkdown);
  EXPECT_NE(markdown.find("confusion: esf, sigma_mm=0"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("**1**"), std::string::npos);  // the diagonal is bold

  // A scene without the dataset's objects is a "none" row whose right answer is the "none"
  // column, not a second "none" column.
  const nlohmann::json absent = MakeConfusion(
      plan, {Trial("esf", 0, "cup", "cup"), Trial("esf", 0, "none", "", TrialStatus::kNotFound),
             Trial("esf", 0, "none", "cup")});
  EXPECT_EQ(absent["matrices"][0]["objects"], nlohmann::json({"cup"}));
  EXPECT_EQ(absent["matrices"][0]["counts"], nlohmann::json({{1, 0}, {1, 1}}));
  EXPECT_NE(ConfusionTables(absent, TableFormat::kCsv).find("esf,0,none,none,1"),
            std::string::npos);
}

}  // namespace
}  // namespace evalrun
