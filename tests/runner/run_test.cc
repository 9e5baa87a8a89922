// Library-level tests of the runner's plan, rows and summaries: sweep expansion, condition
// materialisation, the journal's JSON form of a row, trials.csv round trips and the summary
// aggregation on hand-made rows.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "report/run_report.h"
#include "runner/experiment.h"
#include "runner/results.h"
#include "test_config.h"
#include "util/error.h"

namespace evalrun {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A fresh folder per test under the system temp folder.
class RunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              (std::string("evalrun_runner_") +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = folder_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  // A config that LoadExperiment accepts without reading the dataset; `extra` members replace
  // its own.
  std::string Config(const std::string& name, const std::string& extra) {
    return Write(name, WithMembers(std::string(R"({"name": "lib", "dataset": ")") +
                                       EVALRUN_SOURCE_DIR + R"(/datasets/quickstart.json",
                 "objects": ["sphere_red", "cube_green"],
                 "descriptors": [{"type": "esf"}, {"type": "grsd"}]})",
                                   extra));
  }
  // LoadExperiment's error for Config(name, extra), or "(no error)".
  std::string LoadError(const std::string& name, const std::string& extra) {
    try {
      LoadExperiment(Config(name, extra), {});
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path folder_;
};

SweepAxis Axis(const std::string& key, std::vector<json> values) {
  SweepAxis axis;
  axis.key = key;
  axis.values = std::move(values);
  return axis;
}

// Bit-exact equality of doubles (NaN equal to NaN of the same bits).
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

#define EXPECT_SAME_DOUBLE(a, b) \
  EXPECT_TRUE(SameBits((a), (b)) || (std::isnan(a) && std::isnan(b))) << (a) << " vs " << (b)

void ExpectSameRow(const TrialRow& a, const TrialRow& b) {
  EXPECT_EQ(a.trial, b.trial);
  EXPECT_EQ(a.descriptor, b.descriptor);
  EXPECT_EQ(a.condition, b.condition);
  EXPECT_EQ(a.object, b.object);
  EXPECT_EQ(a.view, b.view);
  EXPECT_SAME_DOUBLE(a.view_azimuth_deg, b.view_azimuth_deg);
  EXPECT_SAME_DOUBLE(a.view_elevation_deg, b.view_elevation_deg);
  EXPECT_SAME_DOUBLE(a.view_roll_deg, b.view_roll_deg);
  EXPECT_SAME_DOUBLE(a.view_distance_m, b.view_distance_m);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.predicted_object, b.predicted_object);
  EXPECT_EQ(a.rank, b.rank);
  EXPECT_EQ(a.correct, b.correct);
  EXPECT_SAME_DOUBLE(a.match_distance, b.match_distance);
  EXPECT_SAME_DOUBLE(a.truth_distance, b.truth_distance);
  EXPECT_SAME_DOUBLE(a.rot_err_deg, b.rot_err_deg);
  EXPECT_SAME_DOUBLE(a.trans_err_mm, b.trans_err_mm);
  EXPECT_SAME_DOUBLE(a.add_mm, b.add_mm);
  EXPECT_SAME_DOUBLE(a.adds_mm, b.adds_mm);
  EXPECT_EQ(a.pose_ok, b.pose_ok);
  EXPECT_SAME_DOUBLE(a.inlier_fraction, b.inlier_fraction);
  EXPECT_SAME_DOUBLE(a.render_score, b.render_score);
  EXPECT_EQ(a.icp_iterations, b.icp_iterations);
  EXPECT_SAME_DOUBLE(a.yaw_err_deg, b.yaw_err_deg);
  EXPECT_SAME_DOUBLE(a.yaw_confidence, b.yaw_confidence);
  EXPECT_EQ(a.loc, b.loc);
  EXPECT_EQ(a.winnr, b.winnr);
  EXPECT_SAME_DOUBLE(a.winsz, b.winsz);
  EXPECT_SAME_DOUBLE(a.integrity, b.integrity);
  EXPECT_SAME_DOUBLE(a.t_render_ms, b.t_render_ms);
  EXPECT_SAME_DOUBLE(a.t_preprocess_ms, b.t_preprocess_ms);
  EXPECT_SAME_DOUBLE(a.t_feature_ms, b.t_feature_ms);
  EXPECT_SAME_DOUBLE(a.t_match_ms, b.t_match_ms);
  EXPECT_SAME_DOUBLE(a.t_pose_ms, b.t_pose_ms);
  EXPECT_EQ(a.cluster, b.cluster);
  EXPECT_SAME_DOUBLE(a.icp_rmse_mm, b.icp_rmse_mm);
  ASSERT_EQ(a.est_pose.size(), b.est_pose.size());
  for (size_t i = 0; i < a.est_pose.size(); ++i) EXPECT_SAME_DOUBLE(a.est_pose[i], b.est_pose[i]);
  EXPECT_EQ(a.detection, b.detection);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  ASSERT_EQ(a.extras.size(), b.extras.size());
  for (const auto& [name, value] : a.extras) {
    ASSERT_EQ(b.extras.count(name), 1u) << name;
    EXPECT_SAME_DOUBLE(value, b.extras.at(name)) << name;
  }
}

// A row whose doubles need all 17 digits, with a NaN or two.
TrialRow AwkwardRow(int64_t trial, const std::string& descriptor, std::vector<json> condition) {
  TrialRow r;
  r.trial = trial;
  r.descriptor = descriptor;
  r.condition = std::move(condition);
  r.object = "cube_green";
  r.view = 3;
  r.view_azimuth_deg = 0.1 + 0.2;  // 0.30000000000000004
  r.view_elevation_deg = 1.0 / 3.0;
  r.view_roll_deg = -1e-300;
  r.view_distance_m = 0.7000000000000001;
  r.points = 1234;
  r.predicted_object = "sphere_red";
  r.rank = 2;
  r.correct = false;
  r.match_distance = 123456789.12345679;
  r.truth_distance = 2.0 / 3.0;
  r.rot_err_deg = std::nextafter(5.0, 6.0);
  r.trans_err_mm = 2.2250738585072014e-308;
  r.add_mm = kNaN;
  r.adds_mm = 1.7976931348623157e308;
  r.pose_ok = true;
  r.inlier_fraction = kNaN;
  r.render_score = 0.1 + 0.7;
  r.icp_iterations = 17;
  r.yaw_err_deg = 1.0 / 7.0;
  r.yaw_confidence = std::numeric_limits<double>::infinity();  // a one-mode yaw vote
  r.loc = 1;
  r.winnr = 2;
  r.winsz = 0.047972222222222215;
  r.integrity = kNaN;
  r.t_render_ms = 3.14159265358979;
  r.t_preprocess_ms = 0;
  r.t_feature_ms = 1e-7;
  r.t_match_ms = 42.000000000000007;
  r.t_pose_ms = 6.02214076e23;
  r.cluster = 3;
  r.icp_rmse_mm = 1.0 / 3.0;
  for (int i = 0; i < 12; ++i) r.est_pose.push_back(0.1 * i + 1.0 / 7.0 - (i == 5 ? 1e-300 : 0));
  r.status = TrialStatus::kRefineFailed;
  r.message = "icp diverged";
  r.extras["achieved.occlusion.fraction"] = 0.1 + 0.2;
  r.extras["achieved.depth_noise.sigma_mm"] = 1.0 / 3.0;
  return r;
}

// ---- SweepConditions / ApplyCondition ------------------------------------------------------

TEST(SweepConditionsTest, GridOrderHasTheLastAxisFastest) {
  const std::vector<SweepAxis> sweep = {Axis("a", {1, 2}), Axis("b", {"x", "y", "z"})};
  const auto conditions = SweepConditions(sweep);
  const std::vector<std::vector<json>> expected = {{1, "x"}, {1, "y"}, {1, "z"},
                                                   {2, "x"}, {2, "y"}, {2, "z"}};
  EXPECT_EQ(conditions, expected);
}

TEST(SweepConditionsTest, ThreeAxesAndNoSweep) {
  const auto three = SweepConditions({Axis("a", {0, 1}), Axis("b", {0, 1}), Axis("c", {0, 1})});
  ASSERT_EQ(three.size(), 8u);
  for (size_t i = 0; i < three.size(); ++i) {  // binary counting, c the lowest bit
    EXPECT_EQ(three[i][0], static_cast<int>((i >> 2) & 1)) << i;
    EXPECT_EQ(three[i][1], static_cast<int>((i >> 1) & 1)) << i;
    EXPECT_EQ(three[i][2], static_cast<int>(i & 1)) << i;
  }
  const auto none = SweepConditions({});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_TRUE(none[0].empty());
  EXPECT_EQ(ConditionLabel({}, {}), "all");
}

TEST_F(RunnerTest, ApplyConditionSetsTheSweptValues) {
  const std::string path = Config("sweep.json", R"(,
      "test": {"sampler": "random", "count": 4},
      "sweep": [{"key": "perturb.depth_noise.sigma_mm", "values": [0, 3]},
                {"key": "test.count", "values": [2, 7]},
                {"key": "descriptors[1].radius", "values": [0.02, 0.03]}])");
  const Experiment experiment = LoadExperiment(path, {});
  ASSERT_EQ(experiment.options.sweep.size(), 3u);
  const auto conditions = SweepConditions(experiment.options.sweep);
  ASSERT_EQ(conditions.size(), 8u);
  const Experiment c = ApplyCondition(experiment, {3, 7, 0.03});
  EXPECT_EQ(c.options.test.count, 7);
  // The perturbation chain gained a depth_noise entry with the swept sigma.
  const json chain = c.perturb->ToJson();
  ASSERT_TRUE(chain.is_array()) << chain.dump();
  bool found = false;
  for (const json& item : chain) {
    if (item.value("type", "") == "depth_noise") {
      found = true;
      EXPECT_EQ(item.at("sigma_mm").get<double>(), 3.0) << chain.dump();
    }
  }
  EXPECT_TRUE(found) << chain.dump();
  ASSERT_EQ(c.descriptors.size(), 2u);
  EXPECT_EQ(c.descriptors[1].options.at("radius").get<double>(), 0.03)
      << c.descriptors[1].options.dump();
  // Untouched: the base experiment, and the other descriptor.
  EXPECT_EQ(experiment.options.test.count, 4);
  EXPECT_EQ(c.descriptors[0].options, experiment.descriptors[0].options);
  // A condition is a different experiment: another hash, and each condition its own.
  const Experiment other = ApplyCondition(experiment, {0, 7, 0.03});
  EXPECT_NE(c.hash, other.hash);
  EXPECT_EQ(ApplyCondition(experiment, {3, 7, 0.03}).hash, c.hash);
  EXPECT_EQ(ConditionLabel(experiment.options.sweep, {3, 7, 0.03}),
            "perturb.depth_noise.sigma_mm=3, test.count=7, descriptors[1].radius=0.03");
}

TEST_F(RunnerTest, AlsoKeysTakeTheAxisValue) {
  const Experiment experiment = LoadExperiment(Config("also.json", R"(,
      "train": {"sampler": "surface", "count": 1},
      "test": {"sampler": "surface", "count": 2},
      "sweep": [{"key": "test.surface_noise_mm", "values": [0.5, 2],
                 "also": ["train.surface_noise_mm"]}])"),
                                               {});
  const Experiment c = ApplyCondition(experiment, {2});
  EXPECT_EQ(c.options.test.surface_noise_mm, 2.0);
  EXPECT_EQ(c.options.train.surface_noise_mm, 2.0);
  EXPECT_EQ(experiment.options.train.surface_noise_mm, 0.0);
  // One axis, named by its key.
  EXPECT_EQ(ConditionLabel(experiment.options.sweep, {2}), "test.surface_noise_mm=2");
  const std::string twice = LoadError("a.json", R"(,
      "sweep": [{"key": "test.count", "values": [1]},
                {"key": "test.distance", "values": [0.5], "also": ["test.count"]}])");
  EXPECT_NE(twice.find("sweep[1].also[0]"), std::string::npos) << twice;
  const std::string itself = LoadError("b.json", R"(,
      "sweep": [{"key": "test.count", "values": [1], "also": ["test.count"]}])");
  EXPECT_NE(itself.find("also[0]"), std::string::npos) << itself;
  const std::string bad = LoadError("c.json", R"(,
      "sweep": [{"key": "test.count", "values": [1], "also": ["test.no_such_key"]}])");
  EXPECT_NE(bad.find("sweep[0]"), std::string::npos) << bad;
  EXPECT_NE(bad.find("no_such_key"), std::string::npos) << bad;
}

TEST_F(RunnerTest, ABadSweepValueOrKeyFailsAtLoadNamingTheSweep) {
  // BUG (src/runner/experiment.cc:182, ApplyCondition): a bad value of a perturb.<type>.<option>
  // sweep key is reported as "v.json: perturb[0].sigma_mm: expected ..." (a key path the file
  // does not have) instead of "...: sweep[0] (perturb.depth_noise.sigma_mm = -1): ...": the
  // origin is stored under the sweep key, not under the chain key path the reader looks up.
  const std::string bad_value =
      LoadError("v.json", R"(, "sweep": [{"key": "perturb.depth_noise.sigma_mm",
                                          "values": [0, -1]}])");
  EXPECT_NE(bad_value.find("sweep[0]"), std::string::npos) << bad_value;
  EXPECT_NE(bad_value.find("sigma_mm"), std::string::npos) << bad_value;
  const std::string bad_key =
      LoadError("k.json", R"(, "sweep": [{"key": "test.no_such_key", "values": [1]}])");
  EXPECT_NE(bad_key.find("sweep[0]"), std::string::npos) << bad_key;
  EXPECT_NE(bad_key.find("no_such_key"), std::string::npos) << bad_key;
  const std::string bad_type =
      LoadError("t.json", R"(, "sweep": [{"key": "perturb.no_such_type.x", "values": [1]}])");
  EXPECT_NE(bad_type.find("sweep[0]"), std::string::npos) << bad_type;
  const std::string twice = LoadError("d.json", R"(, "sweep": [{"key": "test.count", "values": [1]},
                                        {"key": "test.count", "values": [2]}])");
  EXPECT_NE(twice.find("sweep[1]"), std::string::npos) << twice;
}

TEST_F(RunnerTest, DescriptorLabelsNameRowsAndMustBeUnique) {
  const Experiment labelled =
      LoadExperiment(Config("labelled.json", R"(, "descriptors": [{"type": "esf"},
                                 {"type": "esf", "label": "esf-2k", "samples": 2000}])"),
                     {});
  ASSERT_EQ(labelled.descriptors.size(), 2u);
  EXPECT_EQ(labelled.descriptors[0].label, "esf");
  EXPECT_EQ(labelled.descriptors[1].label, "esf-2k");
  EXPECT_NE(labelled.descriptors[0].options, labelled.descriptors[1].options);
  try {
    LoadExperiment(Config("twice.json", R"(, "descriptors": [{"type": "esf"}, {"type": "esf"}])"),
                   {});
    ADD_FAILURE() << "duplicate labels accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("twice.json"), std::string::npos) << message;
    EXPECT_NE(message.find("descriptors[1]"), std::string::npos) << message;
  }
}

// ---- TrialRow JSON (the journal's form) ----------------------------------------------------

TEST(TrialRowTest, JsonRoundTripIsLosslessIncludingNaN) {
  const TrialRow row = AwkwardRow(41, "grsd", {json(3), json("low"), json::array({50, 60})});
  const json j = row.ToJson();
  EXPECT_TRUE(j.at("add_mm").is_null());
  EXPECT_TRUE(j.at("inlier_fraction").is_null());
  ExpectSameRow(TrialRow::FromJson(j), row);
  // Through text too, as the journal stores it.
  ExpectSameRow(TrialRow::FromJson(json::parse(j.dump())), row);
  // A default row: every error NaN.
  const TrialRow empty;
  const TrialRow back = TrialRow::FromJson(json::parse(empty.ToJson().dump()));
  ExpectSameRow(back, empty);
  EXPECT_TRUE(std::isnan(back.rot_err_deg));
  // A row that lacks a key is an exception, not a default.
  json cut = j;
  cut.erase("status");
  EXPECT_THROW(TrialRow::FromJson(cut), json::exception);
}

// ---- trials.csv ----------------------------------------------------------------------------

TEST_F(RunnerTest, TrialsCsvRoundTripsBitExactWithAwkwardMessages) {
  const std::vector<SweepAxis> sweep = {Axis("perturb.depth_noise.sigma_mm", {0, 3, 0.5}),
                                        Axis("label", {"a,b", "say \"hi\""}),
                                        Axis("test.distance_range", {json::array({50, 60})})};
  std::vector<TrialRow> rows;
  const std::vector<std::string> messages = {"",
                                             "plain",
                                             "with, commas, here",
                                             "with \"quotes\" and \"\"doubled\"\"",
                                             "two\nlines",
                                             "crlf\r\nline",
                                             "trailing comma,",
                                             " leading and trailing spaces ",
                                             "\"",
                                             ",",
                                             "\n"};
  for (size_t i = 0; i < messages.size(); ++i) {
    TrialRow r = AwkwardRow(static_cast<int64_t>(i), i % 2 ? "esf" : "grsd",
                            {sweep[0].values[i % 3], sweep[1].values[i % 2], sweep[2].values[0]});
    r.message = messages[i];
    r.status = i % 3 ? TrialStatus::kFailed : TrialStatus::kOk;
    r.view_azimuth_deg = std::ldexp(1.0 + static_cast<double>(i) * 1e-15, static_cast<int>(i));
    if (i == 4) r.rot_err_deg = kNaN;
    rows.push_back(r);
  }
  const std::string csv = TrialsCsv(rows, sweep);
  const std::string path = Write("trials.csv", csv);
  const std::vector<TrialRow> back = ReadTrialsCsv(path, sweep);
  ASSERT_EQ(back.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    ExpectSameRow(back[i], rows[i]);
  }
  // Writing what was read gives the same bytes.
  EXPECT_EQ(TrialsCsv(back, sweep), csv);
  // The header: DESIGN.md's columns in order, the sweep keys between descriptor and object.
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::vector<std::string> in_order = {"descriptor",
                                             "perturb.depth_noise.sigma_mm",
                                             "label",
                                             "test.distance_range",
                                             "object",
                                             "view",
                                             "predicted_object",
                                             "correct",
                                             "rot_err_deg",
                                             "trans_err_mm",
                                             "add_mm",
                                             "pose_ok",
                                             "t_render_ms",
                                             "t_feature_ms",
                                             "t_match_ms",
                                             "t_pose_ms",
                                             "status",
                                             "message"};
  size_t at = 0;
  for (const std::string& column : in_order) {
    const size_t found = ("," + header + ",").find("," + column + ",", at);
    ASSERT_NE(found, std::string::npos) << column << " after position " << at << " in " << header;
    at = found + column.size();
  }
}

TEST_F(RunnerTest, ReadTrialsCsvRejectsForeignFilesNamingFileAndLine) {
  const std::vector<SweepAxis> sweep = {Axis("s", {0, 3})};
  const std::string csv = TrialsCsv({AwkwardRow(0, "esf", {3})}, sweep);
  // Another sweep's header.
  const std::string path = Write("t.csv", csv);
  try {
    ReadTrialsCsv(path, {Axis("other", {0, 3})});
    ADD_FAILURE() << "no error for another sweep's header";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv: line 1: column 3: expected \"other\", found "
                                         "\"s\""),
              std::string::npos)
        << e.what();
  }
  // A file of an evalrun before the BOP columns: the first missing column named.
  std::string old_header = csv;
  const size_t bop = old_header.find("bop_mssd,bop_mspd,");
  ASSERT_NE(bop, std::string::npos);
  old_header.erase(bop, std::string("bop_mssd,bop_mspd,").size());
  try {
    ReadTrialsCsv(Write("old.csv", old_header), sweep);
    ADD_FAILURE() << "no error for an older header";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected \"bop_mssd\", found \"pose_ok\""),
              std::string::npos)
        << e.what();
  }
  // A sweep cell that is not one of the axis values.
  try {
    ReadTrialsCsv(path, {Axis("s", {0, 4})});
    ADD_FAILURE() << "no error for a sweep value the axis does not have";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  // A non-number in a number column.
  std::string broken = csv;
  const size_t pos = broken.find("0.30000000000000004");
  ASSERT_NE(pos, std::string::npos) << csv;
  broken.replace(pos, 19, "zero");
  try {
    ReadTrialsCsv(Write("b.csv", broken), sweep);
    ADD_FAILURE() << "no error for a bad number";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.csv: line 2: view_azimuth_deg"), std::string::npos)
        << e.what();
  }
}

// ---- MakeSummary ---------------------------------------------------------------------------

TrialRow Trial(int64_t trial, const std::string& descriptor, std::vector<json> condition,
               bool correct, bool pose_ok, double rot, double trans, double add,
               const std::string& status = "ok") {
  TrialRow r;
  r.trial = trial;
  r.descriptor = descriptor;
  r.condition = std::move(condition);
  r.object = "cube_green";
  r.view = static_cast<int>(trial);
  r.predicted_object = correct ? "cube_green" : "sphere_red";
  r.rank = correct ? 1 : 2;
  r.correct = correct;
  r.pose_ok = pose_ok;
  r.rot_err_deg = rot;
  r.trans_err_mm = trans;
  r.add_mm = add;
  r.adds_mm = add;
  r.status = *ParseStatus(status);
  r.t_render_ms = 10.0 + static_cast<double>(trial);
  r.t_feature_ms = 2.0 * static_cast<double>(trial + 1);
  r.t_match_ms = 1;
  r.t_pose_ms = 3;
  if (status == "failed") {
    r.predicted_object.clear();
    r.rank = 0;
    r.correct = false;
    r.pose_ok = false;
    r.rot_err_deg = r.trans_err_mm = r.add_mm = r.adds_mm = kNaN;
    r.t_feature_ms = r.t_match_ms = r.t_pose_ms = 0;
    r.message = "empty view: no object points after preprocessing";
  }
  return r;
}

SummaryPlan Plan(const std::vector<SweepAxis>& sweep, std::vector<std::string> descriptors,
                 int top_k) {
  SummaryPlan plan;
  plan.experiment = "hand";
  plan.sweep = sweep;
  plan.descriptors = std::move(descriptors);
  plan.top_k = top_k;
  return plan;
}

const json& RowOf(const json& summary, const std::string& descriptor, const json& condition) {
  for (const json& row : summary.at("rows"))
    if (row.at("descriptor") == descriptor && row.at("condition") == condition) return row;
  static const json kNone;
  ADD_FAILURE() << "no row " << descriptor << " " << condition.dump() << " in " << summary.dump(1);
  return kNone;
}

TEST(MakeSummaryTest, HandComputedRatesAndMedians) {
  const std::vector<SweepAxis> sweep = {Axis("sigma_mm", {0, 3})};
  std::vector<TrialRow> rows = {
      Trial(0, "esf", {0}, true, true, 1, 10, 5),       // right, good pose
      Trial(1, "esf", {0}, true, false, 10, 30, 20),    // right, bad pose
      Trial(2, "esf", {0}, false, false, 50, 500, 80),  // wrong: errors not in the stats
      Trial(3, "esf", {0}, false, false, kNaN, kNaN, kNaN, "failed"),
      Trial(4, "esf", {0}, true, true, 2, 6, 4, "refine_failed"),  // scored with its pose
  };
  TrialRow rejected = Trial(5, "esf", {0}, true, true, 3, 3, 3, "rejected");
  rejected.inlier_fraction = 0.1;
  rows.push_back(rejected);
  SummaryPlan plan = Plan(sweep, {"esf"}, 2);
  TrainInfo info;
  info.views = 72;
  info.seconds = 1.5;
  info.from_cache = true;
  plan.train = {info, info};
  const json summary = MakeSummary(plan, rows);
  EXPECT_EQ(summary.at("experiment"), "hand");
  ASSERT_EQ(summary.at("rows").size(), 1u) << "the condition without trials is left out";
  const json& row = RowOf(summary, "esf", {{"sigma_mm", 0}});
  EXPECT_EQ(row.at("n_trials"), 6);
  EXPECT_EQ(row.at("n_failed"), 1);
  EXPECT_EQ(row.at("n_rejected"), 1);
  // Correct: trials 0, 1, 4 of 6 (the failed and the rejected trial count as wrong).
  EXPECT_DOUBLE_EQ(row.at("recognition_rate").get<double>(), 3.0 / 6.0);
  EXPECT_DOUBLE_EQ(row.at("pose_success_rate").get<double>(), 2.0 / 6.0);
  // top-2: trial 2 is ranked second.
  ASSERT_EQ(row.at("top_k_rates").size(), 2u);
  EXPECT_DOUBLE_EQ(row.at("top_k_rates")[1].get<double>(), 4.0 / 6.0);
  // Errors over the correct trials with a pose: rot {1, 10, 2}, trans {10, 30, 6}, add {5, 20, 4}.
  EXPECT_DOUBLE_EQ(row.at("rot_err_deg").at("median").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(row.at("rot_err_deg").at("mean").get<double>(), 13.0 / 3.0);
  EXPECT_DOUBLE_EQ(row.at("rot_err_deg").at("rmse").get<double>(), std::sqrt(105.0 / 3.0));
  EXPECT_DOUBLE_EQ(row.at("trans_err_mm").at("median").get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(row.at("trans_err_mm").at("mean").get<double>(), 46.0 / 3.0);
  EXPECT_DOUBLE_EQ(row.at("add_mm").at("median").get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(row.at("add_mm").at("mean").get<double>(), 29.0 / 3.0);
  // Times: render over every trial (10..15: median 12.5); feature without the failed trial
  // (2, 4, 6, 10, 12: median 6).
  EXPECT_DOUBLE_EQ(row.at("time_ms").at("render").at("median").get<double>(), 12.5);
  EXPECT_DOUBLE_EQ(row.at("time_ms").at("feature").at("median").get<double>(), 6.0);
  for (const char* stage : {"render", "feature", "match", "pose"})
    for (const char* stat : {"mean", "median", "p95"})
      EXPECT_TRUE(row.at("time_ms").at(stage).contains(stat)) << stage << "." << stat;
  EXPECT_EQ(row.at("train").at("views"), 72);
  EXPECT_EQ(row.at("train").at("seconds"), 1.5);
  EXPECT_EQ(row.at("train").at("from_cache"), true);
  EXPECT_DOUBLE_EQ(row.at("inlier_fraction").at("median").get<double>(), 0.1);
}

TEST(MakeSummaryTest, LocalisationAndYawStatistics) {
  std::vector<TrialRow> rows;
  for (int i = 0; i < 4; ++i) rows.push_back(Trial(i, "cch", {}, true, true, 5, 5, 5));
  // Localised 3 of 4 (the last not searched at all), yaw errors 10, 20, 40, 170 (mirrored).
  const int loc[4] = {1, 1, 0, -1};
  const double yaw[4] = {10, 20, 40, 170};
  for (int i = 0; i < 4; ++i) {
    rows[i].loc = loc[i];
    rows[i].winnr = loc[i] == 1 ? i + 1 : 0;
    rows[i].winsz = loc[i] == 1 ? 0.02 * (i + 1) : kNaN;
    rows[i].integrity = loc[i] == 1 ? 0.8 : kNaN;
    rows[i].yaw_err_deg = yaw[i];
  }
  const json summary = MakeSummary(Plan({}, {"cch"}, 1), rows);
  const json& row = RowOf(summary, "cch", json::object());
  EXPECT_EQ(row.at("localisation").at("n"), 3);
  EXPECT_DOUBLE_EQ(row.at("localisation").at("loc_rate").get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(row.at("localisation").at("winnr").at("mean").get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(row.at("localisation").at("winsz").at("mean").get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(row.at("yaw_err_deg").at("mean").get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(row.at("yaw_within_30_rate").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(row.at("yaw_mirror_rate").get<double>(), 0.25);
  // A row without any search has no localisation block.
  rows = {Trial(0, "esf", {}, true, true, 1, 1, 1)};
  EXPECT_FALSE(RowOf(MakeSummary(Plan({}, {"esf"}, 1), rows), "esf", json::object())
                   .contains("localisation"));
}

TEST(MakeSummaryTest, ByObjectAddsTheObjectAsTheLastAxis) {
  const std::vector<SweepAxis> sweep = {Axis("sigma_mm", {0, 3})};
  std::vector<TrialRow> rows = {Trial(0, "esf", {0}, true, true, 1, 1, 1),
                                Trial(1, "esf", {0}, false, false, 1, 1, 1),
                                Trial(2, "esf", {3}, true, true, 1, 1, 1)};
  rows[1].object = "sphere_red";
  SummaryPlan plan = Plan(sweep, {"esf"}, 1);
  TrainInfo a, b;
  a.views = 10;
  b.views = 20;
  plan.train = {a, b};
  const json summary = MakeSummaryByObject(plan, rows);
  ASSERT_EQ(summary.at("sweep").size(), 2u);
  EXPECT_EQ(summary.at("sweep")[1].at("key"), "object");
  EXPECT_EQ(summary.at("sweep")[1].at("values"), json({"cube_green", "sphere_red"}));
  const json& cube0 = RowOf(summary, "esf", {{"sigma_mm", 0}, {"object", "cube_green"}});
  EXPECT_EQ(cube0.at("n_trials"), 1);
  EXPECT_DOUBLE_EQ(cube0.at("recognition_rate").get<double>(), 1.0);
  const json& sphere0 = RowOf(summary, "esf", {{"sigma_mm", 0}, {"object", "sphere_red"}});
  EXPECT_DOUBLE_EQ(sphere0.at("recognition_rate").get<double>(), 0.0);
  // Training infos follow their condition.
  EXPECT_EQ(
      RowOf(summary, "esf", {{"sigma_mm", 3}, {"object", "cube_green"}}).at("train").at("views"),
      20);
}

TEST(MakeSummaryTest, GroundTruthAsPredictionScoresFullMarks) {
  const std::vector<SweepAxis> sweep = {Axis("sigma_mm", {0, 3})};
  std::vector<TrialRow> rows;
  for (int64_t i = 0; i < 8; ++i)
    for (const char* d : {"esf", "grsd"})
      rows.push_back(Trial(i, d, {i < 4 ? 0 : 3}, true, true, 0, 0, 0));
  const json summary = MakeSummary(Plan(sweep, {"esf", "grsd"}, 3), rows);
  ASSERT_EQ(summary.at("rows").size(), 4u);
  // Grid order: condition-major, descriptors in plan order.
  EXPECT_EQ(summary["rows"][0]["descriptor"], "esf");
  EXPECT_EQ(summary["rows"][1]["descriptor"], "grsd");
  EXPECT_EQ(summary["rows"][2]["condition"], json({{"sigma_mm", 3}}));
  for (const json& row : summary.at("rows")) {
    EXPECT_EQ(row.at("n_trials"), 4);
    EXPECT_EQ(row.at("n_failed"), 0);
    EXPECT_EQ(row.at("recognition_rate").get<double>(), 1.0);
    EXPECT_EQ(row.at("pose_success_rate").get<double>(), 1.0);
    for (const char* key : {"rot_err_deg", "trans_err_mm"})
      for (const char* stat : {"mean", "median", "rmse"})
        EXPECT_EQ(row.at(key).at(stat).get<double>(), 0.0) << key << "." << stat;
    EXPECT_EQ(row.at("add_mm").at("median").get<double>(), 0.0);
    for (const json& rate : row.at("top_k_rates")) EXPECT_EQ(rate.get<double>(), 1.0);
  }
}

TEST(MakeSummaryTest, RowOrderDoesNotChangeTheSummary) {
  const std::vector<SweepAxis> sweep = {Axis("sigma_mm", {0, 3})};
  std::vector<TrialRow> rows;
  for (int64_t i = 0; i < 20; ++i) {
    const double e = 0.1 * static_cast<double>((i * 7) % 11) + 1e-3 * static_cast<double>(i);
    rows.push_back(Trial(i, i % 3 ? "esf" : "grsd", {i % 2 ? 3 : 0}, i % 4 != 0, i % 5 != 0, e,
                         3 * e, 2 * e, i == 7 ? "failed" : "ok"));
  }
  const SummaryPlan plan = Plan(sweep, {"esf", "grsd"}, 1);
  const json summary = MakeSummary(plan, rows);
  std::mt19937 rng(7);
  std::shuffle(rows.begin(), rows.end(), rng);
  EXPECT_EQ(MakeSummary(plan, rows).dump(), summary.dump());
}

TEST(MakeSummaryTest, AllFailedRowHasZeroRatesAndNullErrors) {
  const std::vector<SweepAxis> sweep;
  std::vector<TrialRow> rows;
  for (int64_t i = 0; i < 3; ++i)
    rows.push_back(Trial(i, "esf", {}, false, false, kNaN, kNaN, kNaN, "failed"));
  const json summary = MakeSummary(Plan(sweep, {"esf"}, 1), rows);
  ASSERT_EQ(summary.at("rows").size(), 1u);
  const json& row = summary["rows"][0];
  EXPECT_EQ(row.at("condition"), json::object());
  EXPECT_EQ(row.at("n_failed"), 3);
  EXPECT_EQ(row.at("recognition_rate").get<double>(), 0.0);
  EXPECT_EQ(row.at("pose_success_rate").get<double>(), 0.0);
  EXPECT_TRUE(row.at("rot_err_deg").at("median").is_null());
  // The summary is valid JSON text (no bare NaN).
  EXPECT_NO_THROW(json::parse(summary.dump()));
}

TEST(MakeSummaryTest, PlanFromSummaryGivesThePlanBack) {
  const std::vector<SweepAxis> sweep = {Axis("sigma_mm", {0, 3}), Axis("mode", {"a", "b"})};
  SummaryPlan plan = Plan(sweep, {"esf", "grsd"}, 2);
  plan.train.resize(8);
  for (size_t i = 0; i < plan.train.size(); ++i) {
    plan.train[i].views = 10 + i;
    plan.train[i].seconds = 0.5 * static_cast<double>(i);
  }
  std::vector<TrialRow> rows;
  int64_t t = 0;
  for (const auto& c : SweepConditions(sweep))
    for (const char* d : {"esf", "grsd"}) rows.push_back(Trial(t++, d, c, true, true, 1, 1, 1));
  const json summary = MakeSummary(plan, rows);
  const SummaryPlan back = PlanFromSummary(json::parse(summary.dump()), "summary.json");
  EXPECT_EQ(back.experiment, plan.experiment);
  EXPECT_EQ(back.descriptors, plan.descriptors);
  EXPECT_EQ(back.top_k, plan.top_k);
  ASSERT_EQ(back.sweep.size(), 2u);
  EXPECT_EQ(back.sweep[1].key, "mode");
  EXPECT_EQ(back.sweep[1].values, sweep[1].values);
  ASSERT_EQ(back.train.size(), plan.train.size());
  for (size_t i = 0; i < plan.train.size(); ++i) {
    EXPECT_EQ(back.train[i].views, plan.train[i].views) << i;
    EXPECT_EQ(back.train[i].seconds, plan.train[i].seconds) << i;
  }
  EXPECT_EQ(MakeSummary(back, rows).dump(), summary.dump());
}

}  // namespace
}  // namespace evalrun
