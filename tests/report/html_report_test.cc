// The HTML report's page and gallery ranking, from a results folder made here (no manifest:
// no pictures). The whole page in a browser: tests/cli/run_cli_test.cc.
#include "report/html_report.h"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "report/gallery.h"
#include "report/run_report.h"
#include "report/summary_fixture.h"
#include "util/files.h"

namespace evalrun {
namespace {

TrialRow Row(int64_t trial, const std::string& descriptor, bool correct, double rot_err_deg) {
  TrialRow row;
  row.trial = trial;
  row.descriptor = descriptor;
  row.condition = {0};
  row.object = trial % 2 ? "cube" : "sphere";
  row.predicted_object = correct ? row.object : "cone";
  row.correct = correct;
  row.rank = correct ? 1 : 0;
  row.pose_ok = correct && rot_err_deg < 5;
  row.rot_err_deg = correct ? rot_err_deg : TrialRow::kNaN;
  row.trans_err_mm = correct ? 1.0 : TrialRow::kNaN;
  return row;
}

std::vector<TrialRow> Rows() {
  std::vector<TrialRow> rows;
  for (int64_t t = 0; t < 12; ++t) {
    rows.push_back(Row(t, "a", t != 3 && t != 7, 0.5 * static_cast<double>(t)));
    rows.push_back(Row(t, "b", t != 5, 1.0));
  }
  rows.back().message = "a </script> in a message";
  rows.front().message = "<!--<script> and invalid UTF-8: \xE9";
  return rows;
}

TEST(GalleryTest, WrongAnswersFirstThenTheLargestErrors) {
  const std::vector<TrialRow> rows = Rows();
  const auto worst = WorstTrials(rows, {"a", "b"}, 4);
  ASSERT_EQ(worst.size(), 2u);
  ASSERT_EQ(worst[0].size(), 4u);
  EXPECT_EQ(worst[0][0]->trial, 3);  // the two wrong ones, by trial
  EXPECT_EQ(worst[0][1]->trial, 7);
  EXPECT_EQ(worst[0][2]->trial, 11);  // then the largest rotation errors
  EXPECT_EQ(worst[0][3]->trial, 10);
  EXPECT_EQ(worst[1][0]->trial, 5);
  EXPECT_TRUE(WorstTrials(rows, {"a"}, 0)[0].empty());
}

TEST(HtmlReportTest, EverySectionAndEveryTrialWithoutARunToRecreate) {
  testing::ScratchFolder scratch;
  SummaryPlan plan;
  plan.experiment = "html_test";
  SweepAxis axis;
  axis.key = "perturb.depth_noise.sigma_mm";
  axis.values = {0};
  plan.sweep = {axis};
  plan.descriptors = {"a", "b"};
  const std::vector<TrialRow> rows = Rows();
  WriteRunFiles(scratch.Path(""), rows, plan.sweep, MakeSummary(plan, rows), false);
  const HtmlReportResult result =
      WriteHtmlReport(scratch.Path(""), scratch.Path("report"), HtmlReportOptions{});
  const std::string html = ReadFile(result.index);
  EXPECT_EQ(result.trials, 24u);
  EXPECT_EQ(result.images, 0u);
  EXPECT_NE(result.gallery_note.find("no images"), std::string::npos) << result.gallery_note;
  for (const char* part :
       {"<!doctype html>", "id=\"context\"", "id=\"summary\"", "id=\"pipelines\"", "id=\"gallery\"",
        "id=\"trials\"", "<table class=\"sortable\">", "Recognition rate (%) per object",
        "took cone for cube", "evalrun show"})
    EXPECT_NE(html.find(part), std::string::npos) << part;
  // The trials' blob cannot end its <script> early, nor open a comment in it; bytes that are
  // not UTF-8 are replaced, not an error.
  EXPECT_NE(html.find("a \\u003c/script> in a message"), std::string::npos);
  EXPECT_EQ(html.find("a </script> in a message"), std::string::npos);
  EXPECT_EQ(html.find("<!--<script>"), std::string::npos);
  EXPECT_NE(html.find("invalid UTF-8: \xEF\xBF\xBD"), std::string::npos);
  // No sweep axis is numeric enough to plot? This one is: one value still makes plots.
  EXPECT_NE(html.find("<svg"), std::string::npos);
}

}  // namespace
}  // namespace evalrun
