#include "report/plots.h"

#include <filesystem>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "dataset/expect_error.h"
#include "report/summary_fixture.h"
#include "util/files.h"

namespace evalrun {
namespace {

using nlohmann::json;
using testing::OneAxisSummary;
using testing::ScratchFolder;

size_t Count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// Every number in a points="…" list and every coordinate attribute must be finite.
void ExpectFiniteCoordinates(const std::string& svg) {
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  const std::regex points("points=\"([^\"]*)\"");
  for (std::sregex_iterator it(svg.begin(), svg.end(), points), end; it != end; ++it)
    EXPECT_TRUE(std::regex_match((*it)[1].str(), std::regex("(-?[0-9.]+,-?[0-9.]+ ?)+")))
        << (*it)[1];
}

TEST(PlotsTest, OneNumericAxisWritesFourPlots) {
  ScratchFolder folder;
  const std::vector<std::string> written = WritePlots(OneAxisSummary(), folder.Path("plots"));
  const std::vector<std::string> expected = {
      folder.Path("plots") + "/recognition_rate_vs_sigma_mm.svg",
      folder.Path("plots") + "/pose_success_rate_vs_sigma_mm.svg",
      folder.Path("plots") + "/rot_err_deg_vs_sigma_mm.svg",
      folder.Path("plots") + "/trans_err_mm_vs_sigma_mm.svg"};
  EXPECT_EQ(written, expected);
  for (const std::string& path : written) {
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const std::string svg = ReadFile(path);
    EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(Count(svg, "<polyline"), 2u) << path;  // one per descriptor
    EXPECT_NE(svg.find(">esf</text>"), std::string::npos);
    EXPECT_NE(svg.find(">grsd</text>"), std::string::npos);
    EXPECT_NE(svg.find(">perturb.depth_noise.sigma_mm</text>"), std::string::npos);
    ExpectFiniteCoordinates(svg);
  }
  // No temporary files left beside the plots.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder.Path("plots")),
                          std::filesystem::directory_iterator()),
            4);
}

TEST(PlotsTest, NaNPointsAreLeftOut) {
  // esf has no rotation error at sigma 4: its line has two points, grsd's three.
  const std::string svg = PlotSvg(OneAxisSummary(), "rot_err_deg", "perturb.depth_noise.sigma_mm");
  const std::regex points("<polyline[^>]*points=\"([^\"]*)\"");
  std::vector<size_t> sizes;
  for (std::sregex_iterator it(svg.begin(), svg.end(), points), end; it != end; ++it)
    sizes.push_back(Count((*it)[1].str(), ","));
  EXPECT_EQ(sizes, (std::vector<size_t>{2, 3}));
  ExpectFiniteCoordinates(svg);
  // Rates use percent on a fixed 0–100 axis.
  const std::string rate =
      PlotSvg(OneAxisSummary(), "recognition_rate", "perturb.depth_noise.sigma_mm");
  EXPECT_NE(rate.find(">100</text>"), std::string::npos);
  EXPECT_NE(rate.find("recognition rate (%)"), std::string::npos);
}

TEST(PlotsTest, NonNumericAxesWriteNothing) {
  ScratchFolder folder;
  json summary = OneAxisSummary();
  summary["sweep"][0]["values"] = {"low", "mid", "high"};
  EXPECT_TRUE(WritePlots(summary, folder.Path("plots")).empty());
  EXPECT_FALSE(std::filesystem::exists(folder.Path("plots")));
  summary["sweep"] = json::array();
  EXPECT_TRUE(WritePlots(summary, folder.Path("plots")).empty());
  summary.erase("sweep");
  EXPECT_TRUE(WritePlots(summary, folder.Path("plots")).empty());
  summary = OneAxisSummary();
  summary["sweep"][0]["values"] = {0, true};  // a bool is not a number
  EXPECT_TRUE(WritePlots(summary, folder.Path("plots")).empty());
  testing::ExpectInputError([&] { PlotSvg(summary, "recognition_rate", "nope"); },
                            {"expected a numeric axis"});
}

TEST(PlotsTest, OtherAxesGiveOneLinePerCombination) {
  json summary = {{"experiment", "grid"},
                  {"sweep",
                   {{{"key", "dataset.model"}, {"values", {"mug", "box"}}},
                    {{"key", "perturb.distance.m"}, {"values", {0.5, 1.0, 1.5}}}}},
                  {"descriptors", {"esf", "vcsh"}},
                  {"rows", json::array()}};
  for (const char* d : {"esf", "vcsh"})
    for (const char* model : {"mug", "box"})
      for (double m : {0.5, 1.0, 1.5})
        summary["rows"].push_back(
            {{"descriptor", d},
             {"condition", {{"dataset.model", model}, {"perturb.distance.m", m}}},
             {"recognition_rate", 1.0 - m / 2},
             {"pose_success_rate", nullptr},
             {"rot_err_deg", {{"median", m * 3}}},
             {"trans_err_mm", {{"median", m * 10}}}});
  ScratchFolder folder;
  const std::vector<std::string> written = WritePlots(summary, folder.path());
  ASSERT_EQ(written.size(), 4u);  // only the distance axis is numeric
  EXPECT_EQ(written[0], folder.path() + "/recognition_rate_vs_m.svg");
  const std::string svg = ReadFile(written[0]);
  EXPECT_EQ(Count(svg, "<polyline"), 4u);
  for (const char* name :
       {">esf, model=mug<", ">esf, model=box<", ">vcsh, model=mug<", ">vcsh, model=box<"})
    EXPECT_NE(svg.find(name), std::string::npos) << name;
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);  // box lines are dashed
  // All pose rates null: no lines, the legend says so, and nothing is NaN.
  const std::string pose = ReadFile(written[1]);
  EXPECT_EQ(Count(pose, "<polyline"), 0u);
  EXPECT_EQ(Count(pose, "(no data)"), 4u);
  ExpectFiniteCoordinates(pose);
}

}  // namespace
}  // namespace evalrun
