// The journal of a run: what a resume reads back, a line a kill cut short, a journal of another
// run, and the refusal to overwrite an unfinished run.

#include "runner/journal.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/error.h"

namespace evalrun {
namespace {

namespace fs = std::filesystem;
using Finished = std::map<int64_t, std::vector<TrialRow>>;

class JournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("evalrun_journal_" +
               std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    path_ = (folder_ / "journal.jsonl").string();
  }
  void TearDown() override { fs::remove_all(folder_); }

  static nlohmann::json Header(const std::string& hash = "abc") {
    return {{"config_hash", hash}, {"shard", "1/1"}, {"test_cases", 3}};
  }
  static TrialRow Row(int64_t trial, const std::string& descriptor) {
    TrialRow row;
    row.trial = trial;
    row.descriptor = descriptor;
    row.object = "banana";
    row.rot_err_deg = 1.0 / 3.0;  // a double that must come back bit-exact
    row.status = TrialStatus::kOk;
    return row;
  }
  std::string Text() const {
    std::ifstream in(path_, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path folder_;
  std::string path_;
  const std::vector<std::string> checked_ = {"config_hash", "shard"};
};

TEST_F(JournalTest, ResumeReadsBackWhatWasRecorded) {
  {
    Finished none;
    Journal journal(path_, Header(), checked_, false, &none);
    EXPECT_FALSE(fs::exists(path_)) << "nothing is written before Open";
    journal.Open();
    journal.Record(0, {Row(0, "esf"), Row(0, "grsd")});
    journal.Record(2, {Row(2, "esf"), Row(2, "grsd")});
  }
  Finished finished;
  Journal again(path_, Header(), checked_, true, &finished);
  ASSERT_EQ(finished.size(), 2u);
  ASSERT_EQ(finished.at(2).size(), 2u);
  EXPECT_EQ(finished.at(2)[1].descriptor, "grsd");
  EXPECT_EQ(finished.at(0)[0].rot_err_deg, 1.0 / 3.0);
}

TEST_F(JournalTest, ALineCutShortRunsAgainAndAppendingStartsOnAFreshLine) {
  {
    Finished none;
    Journal journal(path_, Header(), checked_, false, &none);
    journal.Open();
    journal.Record(0, {Row(0, "esf")});
    journal.Record(1, {Row(1, "esf")});
  }
  std::string text = Text();
  text.resize(text.size() - 10);  // the kill cut the last line
  std::ofstream(path_, std::ios::binary | std::ios::trunc) << text;
  Finished finished;
  {
    Journal journal(path_, Header(), checked_, true, &finished);
    EXPECT_EQ(finished.size(), 1u);
    EXPECT_EQ(finished.count(1), 0u);
    journal.Open();
    journal.Record(1, {Row(1, "esf")});
  }
  Finished after;
  Journal reread(path_, Header(), checked_, true, &after);
  EXPECT_EQ(after.size(), 2u);
  EXPECT_EQ(after.at(1)[0].trial, 1);
}

TEST_F(JournalTest, AnUnfinishedRunIsNeverOverwrittenAndAForeignOneIsRefused) {
  {
    Finished none;
    Journal journal(path_, Header("abc"), checked_, false, &none);
    journal.Open();
  }
  Finished finished;
  try {
    Journal journal(path_, Header("abc"), checked_, false, &finished);
    ADD_FAILURE() << "an existing journal without --resume was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  try {
    Journal journal(path_, Header("other"), checked_, true, &finished);
    ADD_FAILURE() << "a journal of another run was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("config_hash"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another run"), std::string::npos) << e.what();
  }
}

TEST_F(JournalTest, AnEmptyJournalStartsAfresh) {
  std::ofstream(path_).close();
  Finished finished;
  {
    Journal journal(path_, Header(), checked_, true, &finished);
    EXPECT_TRUE(finished.empty());
    journal.Open();  // writes the header the killed run never wrote
    journal.Record(0, {Row(0, "esf")});
  }
  Finished after;
  Journal reread(path_, Header(), checked_, true, &after);
  EXPECT_EQ(after.size(), 1u);
}

}  // namespace
}  // namespace evalrun
