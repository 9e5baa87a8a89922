#include "report/bop.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "dataset/expect_error.h"
#include "report/summary_fixture.h"
#include "util/files.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::ScratchFolder;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  for (size_t end = text.find('\n'); end != std::string::npos; end = text.find('\n', start)) {
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  if (start < text.size()) lines.push_back(text.substr(start));
  return lines;
}

std::vector<std::string> SplitBy(const std::string& text, char c) {
  std::vector<std::string> parts(1);
  for (char ch : text) {
    if (ch == c) {
      parts.emplace_back();
    } else {
      parts.back() += ch;
    }
  }
  return parts;
}

// Seeded random estimates over several images, one time per image as BOP wants.
std::vector<BopEstimate> RandomEstimates(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<BopEstimate> estimates;
  for (int i = 0; i < n; ++i) {
    BopEstimate e;
    e.scene_id = i / 10;
    e.im_id = i / 3;
    e.obj_id = 1 + i % 21;
    e.score = 0.5 + 0.5 * unit(rng);
    e.cam_from_model.rotation =
        Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized().matrix();
    e.cam_from_model.translation =
        Eigen::Vector3d(0.3 * unit(rng), 0.2 * unit(rng), 0.9 + 0.5 * unit(rng));
    e.time_s = (i / 3) % 4 == 0 ? -1 : 0.01 * (i / 3);
    estimates.push_back(e);
  }
  return estimates;
}

TEST(BopCsvTest, HeaderIsExactlyBops) {
  EXPECT_EQ(FormatBopCsv({}), "scene_id,im_id,obj_id,score,R,t,time\n");
  EXPECT_EQ(Lines(FormatBopCsv(RandomEstimates(4))).at(0), "scene_id,im_id,obj_id,score,R,t,time");
}

TEST(BopCsvTest, OneRowHasSevenFieldsWithRRowMajorAndTInMillimetres) {
  BopEstimate e;
  e.scene_id = 48;
  e.im_id = 1017;
  e.obj_id = 5;
  e.score = 0.75;
  // A quarter turn about z: row-major R is 0 -1 0 / 1 0 0 / 0 0 1.
  e.cam_from_model.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  e.cam_from_model.translation = Eigen::Vector3d(0.1, -0.0125, 0.75);
  e.time_s = 0.25;
  const std::vector<std::string> lines = Lines(FormatBopCsv({e}));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1], "48,1017,5,0.75,0 -1 0 1 0 0 0 0 1,100 -12.5 750,0.25");
  const std::vector<std::string> fields = SplitBy(lines[1], ',');
  ASSERT_EQ(fields.size(), 7u);
  EXPECT_EQ(SplitBy(fields[4], ' ').size(), 9u);
  EXPECT_EQ(SplitBy(fields[5], ' ').size(), 3u);
  // Unknown time is BOP's -1.
  e.time_s = -1;
  EXPECT_EQ(SplitBy(Lines(FormatBopCsv({e}))[1], ',').back(), "-1");
}

TEST(BopCsvTest, RoundTripThroughAFileKeepsEveryValue) {
  ScratchFolder folder;
  const std::string path = folder.Path("evalrun-vcsh_lmo-test.csv");
  const std::vector<BopEstimate> written = RandomEstimates(60);
  WriteBopCsv(path, written);
  const std::vector<BopEstimate> read = ReadBopCsv(path);
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    const BopEstimate& a = written[i];
    const BopEstimate& b = read[i];
    EXPECT_EQ(b.scene_id, a.scene_id);
    EXPECT_EQ(b.im_id, a.im_id);
    EXPECT_EQ(b.obj_id, a.obj_id);
    EXPECT_NEAR(b.score, a.score, 1e-9);
    EXPECT_NEAR(b.time_s, a.time_s, 1e-9);
    // 9 significant digits: R to ~1e-9, t (under 2 m = 2000 mm) to ~1e-6 mm.
    EXPECT_LT((b.cam_from_model.rotation - a.cam_from_model.rotation).cwiseAbs().maxCoeff(), 1e-8)
        << i;
    EXPECT_LT((b.cam_from_model.translation - a.cam_from_model.translation).norm(), 1e-8) << i;
    // What bop_toolkit reads is still a rotation.
    const Eigen::Matrix3d& r = b.cam_from_model.rotation;
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-7) << i;
    EXPECT_NEAR(r.determinant(), 1, 1e-7) << i;
  }
  // Atomic: no temporary file left beside it; a second write replaces the first.
  WriteBopCsv(path, {written[0]});
  EXPECT_EQ(ReadBopCsv(path).size(), 1u);
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder.path())) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "evalrun-vcsh_lmo-test.csv");
  }
  EXPECT_EQ(files, 1u);
}

TEST(BopCsvTest, MetresBecomeMillimetresAndBack) {
  BopEstimate e;
  e.cam_from_model.translation = Eigen::Vector3d(0.0123, -0.5, 2.0);
  const std::string text = FormatBopCsv({e});
  EXPECT_NE(text.find(",12.3 -500 2000,"), std::string::npos) << text;
  const std::vector<BopEstimate> read = ParseBopCsv(
      "scene_id,im_id,obj_id,score,R,t,time\n1,2,3,0.5,1 0 0 0 1 0 0 0 1,12.3 -500 2000,-1\n", "x");
  ASSERT_EQ(read.size(), 1u);
  EXPECT_TRUE(read[0].cam_from_model.translation.isApprox(Eigen::Vector3d(0.0123, -0.5, 2.0)));
}

TEST(BopCsvTest, ReaderAcceptsOtherToolsSpacingAndLineEnds) {
  // CRLF, no final newline, several spaces, BOP's 6-digit rotations, a leading '+'.
  const std::vector<BopEstimate> read = ParseBopCsv(
      "scene_id,im_id,obj_id,score,R,t,time\r\n"
      "1,2,3,+0.5,  0.866025 -0.5 0  0.5 0.866025 0 0 0 1 ,1e2 0 -3.5,0.1\r\n"
      "1,2,4,0.25,1 0 0 0 1 0 0 0 1,0 0 0,0.1",
      "x");
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[1].obj_id, 4);
  EXPECT_DOUBLE_EQ(read[0].score, 0.5);
  EXPECT_NEAR(read[0].cam_from_model.rotation(1, 0), 0.5, 1e-12);
  EXPECT_NEAR(read[0].cam_from_model.translation.x(), 0.1, 1e-12);
  EXPECT_TRUE(ParseBopCsv("scene_id,im_id,obj_id,score,R,t,time\n", "x").empty());
}

TEST(BopCsvTest, ReaderErrorsNameFileLineAndField) {
  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  const std::string identity = "1 0 0 0 1 0 0 0 1";
  const auto expect = [&](const std::string& text, std::initializer_list<std::string> parts) {
    ExpectInputError([&] { ParseBopCsv(text, "results.csv"); }, parts);
  };
  expect("scene_id,im_id,obj_id,score,R,t\n", {"results.csv: line 1: ", "expected the BOP header"});
  expect("", {"results.csv: line 1: ", "found \"\""});
  expect(header + "1,2,3,0.5," + identity + ",0 0 0\n",
         {"results.csv: line 2: row: expected 7 fields", "found 6"});
  expect(header + "1,2,3,0.5,1 0 0 0 1 0 0 0,0 0 0,-1\n",
         {"line 2: R: expected 9 numbers", "found 8"});
  expect(header + "1,2,3,0.5," + identity + ",0 0,-1\n", {"line 2: t: expected 3 numbers"});
  expect(header + "1,2,3,high," + identity + ",0 0 0,-1\n",
         {"line 2: score: expected a number, found \"high\""});
  expect(header + "1,-2,3,0.5," + identity + ",0 0 0,-1\n", {"line 2: im_id", "\"-2\""});
  expect(header + "1,2,3,0.5,1 0 0 0 1 0 0 0 x,0 0 0,-1\n", {"line 2: R[8]", "\"x\""});
  expect(header + "1,2,3,0.5,2 0 0 0 1 0 0 0 1,0 0 0,-1\n", {"line 2: R: expected a rotation"});
  expect(header + "1,2,3,0.5,1 0 0 0 1 0 0 0 -1,0 0 0,-1\n", {"line 2: R", "determinant -1"});
  expect(header + "1,2,3,0.5," + identity + ",0 0 0,-3\n", {"line 2: time", "-1 (unknown)"});
  expect(header + "1,2,3,0.5," + identity + ",0 0 0,-1\n\n1,2,3,0.5," + identity + ",0 0 0,-1\n",
         {"line 3: row: expected 7 fields", "found 1"});
  ExpectInputError([] { ReadBopCsv("/nonexistent/evalrun/results.csv"); },
                   {"/nonexistent/evalrun/results.csv", "cannot open"});
}

TEST(BopCsvTest, WriterRefusesWhatBopWouldReject) {
  BopEstimate e;
  std::vector<BopEstimate> two_times = {e, e};
  two_times[0].time_s = 0.5;
  two_times[1].time_s = 0.6;  // same scene and image
  EXPECT_THROW(FormatBopCsv(two_times), std::logic_error);
  std::vector<BopEstimate> summed = two_times;
  SumTimesPerImage(&summed);
  EXPECT_DOUBLE_EQ(summed[0].time_s, 1.1);
  EXPECT_DOUBLE_EQ(summed[1].time_s, 1.1);
  EXPECT_NO_THROW(FormatBopCsv(summed));
  two_times[1].time_s = 0.5005;  // within bop_toolkit's 1 ms
  EXPECT_NO_THROW(FormatBopCsv(two_times));
  two_times[1].time_s = 0.6;
  two_times[1].im_id = 1;  // another image may have another time
  EXPECT_NO_THROW(FormatBopCsv(two_times));
  SumTimesPerImage(&two_times);
  EXPECT_DOUBLE_EQ(two_times[1].time_s, 0.6);  // alone in its image: unchanged
  std::vector<BopEstimate> unknown = {e, e};
  unknown[0].time_s = 0.5;  // e.time_s is -1: the image's total is unknown
  SumTimesPerImage(&unknown);
  EXPECT_EQ(unknown[0].time_s, -1);

  BopEstimate scaled = e;
  scaled.cam_from_model.rotation *= 1.01;
  EXPECT_THROW(FormatBopCsv({scaled}), std::logic_error);
  BopEstimate mirrored = e;
  mirrored.cam_from_model.rotation(2, 2) = -1;
  EXPECT_THROW(FormatBopCsv({mirrored}), std::logic_error);
  BopEstimate nan = e;
  nan.cam_from_model.translation.x() = std::nan("");
  EXPECT_THROW(FormatBopCsv({nan}), std::logic_error);
  BopEstimate negative_time = e;
  negative_time.time_s = -0.5;
  EXPECT_THROW(FormatBopCsv({negative_time}), std::logic_error);
  BopEstimate negative_id = e;
  negative_id.obj_id = -1;
  EXPECT_THROW(FormatBopCsv({negative_id}), std::logic_error);
}

}  // namespace
}  // namespace evalrun
