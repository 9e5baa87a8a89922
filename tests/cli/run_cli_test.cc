// End-to-end tests of `evalrun run` with descriptors, `evalrun report` and `evalrun merge`:
// determinism over threads and shards, resume after a kill, the training cache, --check, failed
// trials, the files of a run and the one-line errors of bad input. Every run is a tiny
// experiment (4 primitives, 18 training views each, ESF and GRSD, a 2-value sweep).

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_config.h"

extern char** environ;

namespace evalrun {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Binary() { return std::string(EVALRUN_BINARY_DIR) + "/evalrun"; }

// Starts the binary with `arguments` (no shell), stdout and stderr to the given files, in the
// working directory `cwd` (default: the test's).
pid_t Spawn(const std::vector<std::string>& arguments, const fs::path& out, const fs::path& err,
            const fs::path& cwd = {}) {
  std::vector<std::string> all = {Binary()};
  all.insert(all.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A minimal RFC 4180 reader: rows of cells (quoted cells may hold commas, quotes, newlines).
std::vector<std::vector<std::string>> ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      row.push_back(cell);
      cell.clear();
      any = true;
    } else if (c == '\n') {
      if (any || !cell.empty()) row.push_back(cell);
      if (!row.empty()) rows.push_back(row);
      row.clear();
      cell.clear();
      any = false;
    } else if (c != '\r') {
      cell += c;
      any = true;
    }
  }
  if (any || !cell.empty()) row.push_back(cell);
  if (!row.empty()) rows.push_back(row);
  return rows;
}

bool IsTimingColumn(const std::string& name) {
  return name.size() > 5 && name.rfind("t_", 0) == 0 && name.substr(name.size() - 3) == "_ms";
}

// trials.csv without its timing columns; the header stays (with the timing columns dropped).
std::vector<std::vector<std::string>> WithoutTimes(const std::vector<std::vector<std::string>>& t) {
  std::vector<std::vector<std::string>> out;
  if (t.empty()) return out;
  for (const auto& row : t) {
    std::vector<std::string> kept;
    for (size_t c = 0; c < row.size(); ++c)
      if (c >= t[0].size() || !IsTimingColumn(t[0][c])) kept.push_back(row[c]);
    out.push_back(kept);
  }
  return out;
}

// Each line of a CSV without its last cell (a BOP results file's time: measured, not a result).
std::string WithoutLastColumn(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

void ExpectSameTrials(const fs::path& a, const fs::path& b) {
  const auto ta = ParseCsv(Slurp(a)), tb = ParseCsv(Slurp(b));
  ASSERT_FALSE(ta.empty()) << a;
  ASSERT_EQ(ta.size(), tb.size()) << a << " vs " << b;
  EXPECT_EQ(ta[0], tb[0]) << "headers differ";
  const auto sa = WithoutTimes(ta), sb = WithoutTimes(tb);
  ASSERT_LT(sa[0].size(), ta[0].size()) << "no timing columns found";
  for (size_t r = 0; r < sa.size(); ++r) {
    ASSERT_EQ(sa[r].size(), sb[r].size()) << "row " << r;
    for (size_t c = 0; c < sa[r].size(); ++c)
      EXPECT_EQ(sa[r][c], sb[r][c]) << "line " << r + 1 << " column " << sa[0][c];
  }
}

// summary.json rows with the given keys of each row erased ("train.seconds": a nested key).
json StripRows(json summary, const std::vector<std::string>& keys) {
  for (json& row : summary.at("rows")) {
    for (const std::string& key : keys) {
      const size_t dot = key.find('.');
      if (dot == std::string::npos) {
        row.erase(key);
      } else if (row.contains(key.substr(0, dot))) {
        row[key.substr(0, dot)].erase(key.substr(dot + 1));
      }
    }
  }
  return summary.at("rows");
}

json LoadJson(const fs::path& path) { return json::parse(Slurp(path)); }

void ExpectOneLineError(const Result& r, const std::string& fragment) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << "no \"" << fragment << "\" in " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// Busy threads for as long as it lives: twice as many as the machine has cores, so whatever
// runs meanwhile runs on a loaded machine (results must not depend on the load).
class BusyLoad {
 public:
  BusyLoad() {
    const unsigned n = 2 * std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < n; ++i)
      threads_.emplace_back([this] {
        volatile uint64_t x = 0;
        while (!stop_.load(std::memory_order_relaxed)) x = x + 1;
      });
  }
  ~BusyLoad() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
  }
  BusyLoad(const BusyLoad&) = delete;
  BusyLoad& operator=(const BusyLoad&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

size_t CountLines(const std::string& text) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

class RunCliTest : public ::testing::Test {
 protected:
  // One training cache and one reference run shared by the tests of the suite (the tests that
  // test the cache use their own).
  static void SetUpTestSuite() {
    suite_ = fs::temp_directory_path() / ("evalrun_run_cli_" + std::to_string(::getpid()));
    fs::remove_all(suite_);
    fs::create_directories(suite_);
  }
  static void TearDownTestSuite() { fs::remove_all(suite_); }

  void SetUp() override {
    folder_ = suite_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(folder_);
  }

  Result Run(const std::vector<std::string>& arguments) {
    const fs::path out = folder_ / "stdout.txt", err = folder_ / "stderr.txt";
    Result r;
    const pid_t pid = Spawn(arguments, out, err);
    if (pid < 0) return r;
    r.exit_code = Wait(pid);
    r.out = Slurp(out);
    r.err = Slurp(err);
    return r;
  }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = folder_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }
  static std::string ConfigText(const std::string& extra = "") {
    return WithMembers(std::string(R"({"name": "run_small", "dataset": ")") + EVALRUN_SOURCE_DIR +
                           R"(/datasets/quickstart.json",
 "objects": ["sphere_red", "cube_green", "cylinder_yellow", "cone_orange"],
 "train": {"sampler": "grid", "azimuth_step_deg": 60, "elevation_count": 3,
           "elevation_step_deg": 20},
 "test": {"sampler": "random", "count": 4, "elevation_deg": [10, 60], "roll_deg": [-15, 15],
          "distance_range": [0.6, 0.9]},
 "descriptors": [{"type": "esf"}, {"type": "grsd"}],
 "sweep": [{"key": "perturb.depth_noise.sigma_mm", "values": [0, 3]}]})",
                       extra);
  }
  // The small config in this test's folder.
  std::string Config(const std::string& extra = "", const std::string& name = "small.json") {
    return Write(name, ConfigText(extra));
  }
  // A run of `config` into `out` with the suite's cache; `more` appended.
  Result RunInto(const std::string& config, const fs::path& out,
                 const std::vector<std::string>& more = {}) {
    std::vector<std::string> arguments = {config,       "--quiet", "--cache",
                                          SuiteCache(), "--out",   out.string()};
    arguments.insert(arguments.end(), more.begin(), more.end());
    return Run(arguments);
  }
  static std::string SuiteCache() { return (suite_ / "cache").string(); }

  // The suite's reference run: the small config, 2 threads, run once.
  fs::path Reference() {
    const fs::path out = suite_ / "reference";
    if (!fs::exists(out / "manifest.json")) {
      const std::string config = (suite_ / "reference.json").string();
      std::ofstream(config) << ConfigText();
      const Result r = RunInto(config, out, {"--threads", "2"});
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    return out;
  }

  static fs::path suite_;
  fs::path folder_;
};

fs::path RunCliTest::suite_;

// ---- 1. threads --------------------------------------------------------------------------

TEST_F(RunCliTest, ThreadCountDoesNotChangeTrialsOrSummary) {
  const fs::path reference = Reference();  // 2 threads
  // One thread, trained afresh (no cache): training must be thread-independent too; and on a
  // loaded machine (the reference ran unloaded): no wall-clock limit may change a result.
  Result one;
  {
    const BusyLoad load;
    one = Run(
        {Config(), "--quiet", "--no-cache", "--threads", "1", "--out", (folder_ / "t1").string()});
  }
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(LoadJson(folder_ / "t1" / "manifest.json").at("wall_clock_caps"), json::array());
  const auto trials = ParseCsv(Slurp(folder_ / "t1" / "trials.csv"));
  EXPECT_EQ(trials.size(), 1u + 2 * 4 * 4 * 2);  // header + conditions x objects x views x desc.
  ExpectSameTrials(reference / "trials.csv", folder_ / "t1" / "trials.csv");
  const json a = LoadJson(reference / "summary.json"),
             b = LoadJson(folder_ / "t1" / "summary.json");
  ASSERT_EQ(a.at("rows").size(), 4u);
  EXPECT_EQ(StripRows(a, {"time_ms", "train.seconds", "train.from_cache"}),
            StripRows(b, {"time_ms", "train.seconds", "train.from_cache"}));
  EXPECT_EQ(LoadJson(folder_ / "t1" / "manifest.json").at("threads"), 1);
  EXPECT_EQ(LoadJson(reference / "manifest.json").at("threads"), 2);
}

// ---- 2. resume ---------------------------------------------------------------------------

TEST_F(RunCliTest, KilledRunResumesToTheUninterruptedResult) {
  const std::string config = Config(R"(, "name": "resume")");
  const std::vector<std::string> more = {"--set", "test.count=8"};
  const fs::path out = folder_ / "killed";
  Reference();  // warm cache: the killed run starts testing at once
  // Uninterrupted, for comparison.
  std::vector<std::string> full_more = more;
  full_more.insert(full_more.end(), {"--threads", "2"});
  const Result full = RunInto(config, folder_ / "full", full_more);
  ASSERT_EQ(full.exit_code, 0) << full.err;

  std::vector<std::string> arguments = {config,    "--quiet",    "--threads", "1",
                                        "--cache", SuiteCache(), "--out",     out.string()};
  arguments.insert(arguments.end(), more.begin(), more.end());
  const pid_t pid = Spawn(arguments, folder_ / "killed_out.txt", folder_ / "killed_err.txt");
  ASSERT_GT(pid, 0);
  const fs::path journal = out / "journal.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  size_t lines = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    lines = CountLines(Slurp(journal));
    if (lines >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_GE(lines, 3u) << "the journal never reached 3 lines: "
                       << Slurp(folder_ / "killed_err.txt");
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before the kill: make it longer";
  EXPECT_TRUE(fs::exists(journal));
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));

  // A kill in the middle of a write: cut the last line in half (no newline at the end).
  std::string text = Slurp(journal);
  ASSERT_FALSE(text.empty());
  if (text.back() == '\n') {
    const size_t start = text.rfind('\n', text.size() - 2) + 1;
    text.resize(start + (text.size() - 1 - start) / 2);
    std::ofstream(journal, std::ios::binary | std::ios::trunc) << text;
  }  // else the kill itself cut the last line short
  const size_t complete_cases = CountLines(text) - 1;  // minus the header

  // Without --resume: refused, naming the journal; the journal is left alone.
  const Result refused = RunInto(config, out, more);
  ExpectOneLineError(refused, "journal.jsonl");
  EXPECT_NE(refused.err.find("--resume"), std::string::npos) << refused.err;
  // --resume with another config's journal: refused.
  std::vector<std::string> other = more;
  other.insert(other.end(), {"--resume", "--set", "seed=2"});
  const Result foreign = RunInto(config, out, other);
  ExpectOneLineError(foreign, "journal.jsonl");
  EXPECT_EQ(Slurp(journal), text) << "a refused run changed the journal";

  std::vector<std::string> resume = more;
  resume.insert(resume.end(), {"--resume", "--threads", "2"});
  const Result resumed = RunInto(config, out, resume);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_FALSE(fs::exists(journal)) << "the journal outlived a finished run";
  ExpectSameTrials(folder_ / "full" / "trials.csv", out / "trials.csv");
  EXPECT_EQ(StripRows(LoadJson(folder_ / "full" / "summary.json"), {"time_ms", "train"}),
            StripRows(LoadJson(out / "summary.json"), {"time_ms", "train"}));
  const json manifest = LoadJson(out / "manifest.json");
  EXPECT_EQ(manifest.at("test_cases_resumed").get<size_t>(), complete_cases);
  EXPECT_GE(complete_cases, 1u);
  EXPECT_EQ(manifest.at("test_cases").get<size_t>(), 2u * 4 * 8);
}

TEST_F(RunCliTest, ResumeOfAnEmptyJournalRunsEverything) {
  const std::string config = Config(R"(, "test": {"sampler": "random", "count": 1})");
  const fs::path out = folder_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "journal.jsonl") << "";  // killed before the header was written
  const Result r = RunInto(config, out, {"--resume"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "journal.jsonl"));
  EXPECT_EQ(LoadJson(out / "manifest.json").at("test_cases").get<size_t>(), 2u * 4);
}

// BUG (src/runner/run.cc RunExperiment + src/cli/main.cc RunTrials): the journal is created
// before training, and a run that then fails with bad input (exit 2, e.g. "descriptors: esf
// could not describe any of the 24 training views") leaves OUT/journal.jsonl with only its
// header behind. The next run into OUT, even with the config fixed, is refused ("an unfinished
// run left this journal: pass --resume"), and --resume is refused too ("the journal belongs to
// another run"): the user has to delete the file by hand. Expected: a refused run leaves no
// journal (DESIGN.md: "a bad config or input ... nothing written").
TEST_F(RunCliTest, RunRefusedDuringTrainingLeavesNoJournal) {
  Reference();
  const std::string config = Config();
  const fs::path out = folder_ / "out";
  const Result refused = RunInto(
      config, out,
      {"--set", "train.distance=60", "--set", "train.elevation_count=1", "--set", "test.count=1"});
  ExpectOneLineError(refused, "training views");
  EXPECT_FALSE(fs::exists(out / "journal.jsonl")) << Slurp(out / "journal.jsonl");
  const Result fixed = RunInto(config, out, {"--set", "test.count=1"});
  EXPECT_EQ(fixed.exit_code, 0) << fixed.err;
}

// ---- 3. shards ---------------------------------------------------------------------------

TEST_F(RunCliTest, ShardsMergeToTheUnshardedRun) {
  const fs::path reference = Reference();
  const std::string config = Config();
  const fs::path a = folder_ / "a", b = folder_ / "b", m = folder_ / "m", m2 = folder_ / "m2";
  const Result ra = RunInto(config, a, {"--shard", "1/2"});
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  const Result rb = RunInto(config, b, {"--shard", "2/2", "--threads", "1"});
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  const size_t rows_a = ParseCsv(Slurp(a / "trials.csv")).size() - 1;
  const size_t rows_b = ParseCsv(Slurp(b / "trials.csv")).size() - 1;
  EXPECT_EQ(rows_a, 32u);
  EXPECT_EQ(rows_b, 32u);

  const Result merged = Run({"merge", a.string(), b.string(), "--out", m.string(), "--quiet"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  ExpectSameTrials(reference / "trials.csv", m / "trials.csv");
  const json full = LoadJson(reference / "summary.json");
  const json joined = LoadJson(m / "summary.json");
  EXPECT_EQ(StripRows(full, {"time_ms", "train"}), StripRows(joined, {"time_ms", "train"}));
  // Intervals are in the rows; the paired tests between rows are the same as well.
  for (const char* key : {"experiment", "sweep", "descriptors", "top_k", "statistics", "pairwise"})
    EXPECT_EQ(full.at(key), joined.at(key)) << key;
  for (const char* file : {"summary.md", "summary.tex", "manifest.json"})
    EXPECT_TRUE(fs::exists(m / file)) << file;
  // The order of the shards on the command line does not matter.
  ASSERT_EQ(Run({"merge", b.string(), a.string(), "--out", m2.string(), "--quiet"}).exit_code, 0);
  EXPECT_EQ(Slurp(m / "trials.csv"), Slurp(m2 / "trials.csv"));

  // The merge has the unsharded run's BOP results too.
  ASSERT_TRUE(fs::exists(reference / "bop"));
  size_t bop_files = 0;
  for (const auto& file : fs::directory_iterator(reference / "bop")) {
    ++bop_files;
    EXPECT_EQ(WithoutLastColumn(Slurp(file.path())),
              WithoutLastColumn(Slurp(m / "bop" / file.path().filename())))
        << file.path();
  }
  EXPECT_GT(bop_files, 0u);

  // A shard whose trials.csv lost its last row.
  const fs::path cut = folder_ / "cut";
  fs::copy(b, cut, fs::copy_options::recursive);
  std::string trials = Slurp(cut / "trials.csv");
  trials.erase(trials.rfind('\n', trials.size() - 2) + 1);
  std::ofstream(cut / "trials.csv", std::ios::trunc) << trials;
  const Result incomplete =
      Run({"merge", a.string(), cut.string(), "--out", (folder_ / "w").string()});
  ExpectOneLineError(incomplete, "cut/trials.csv: expected 32 rows");
  EXPECT_FALSE(fs::exists(folder_ / "w" / "trials.csv"));

  // A shard that read other objects (another machine's files).
  const fs::path other = folder_ / "other";
  fs::copy(b, other, fs::copy_options::recursive);
  json other_manifest = LoadJson(other / "manifest.json");
  other_manifest["inputs_hash"] = "0123456789abcdef";
  std::ofstream(other / "manifest.json", std::ios::trunc) << other_manifest.dump(2);
  ExpectOneLineError(Run({"merge", a.string(), other.string(), "--out", (folder_ / "v").string()}),
                     "other/manifest.json: inputs_hash: expected");

  // A missing shard.
  const Result missing = Run({"merge", a.string(), "--out", (folder_ / "x").string()});
  ExpectOneLineError(missing, "2/2");
  EXPECT_FALSE(fs::exists(folder_ / "x" / "trials.csv"));
  // The same shard twice.
  EXPECT_EQ(Run({"merge", a.string(), a.string(), "--out", (folder_ / "y").string()}).exit_code, 2);
  // Shards of different configs.
  const fs::path c = folder_ / "c";
  ASSERT_EQ(RunInto(config, c, {"--shard", "2/2", "--set", "seed=2"}).exit_code, 0);
  const Result mixed = Run({"merge", a.string(), c.string(), "--out", (folder_ / "z").string()});
  ExpectOneLineError(mixed, "config_hash");
  EXPECT_FALSE(fs::exists(folder_ / "z" / "trials.csv"));
  // Bad --shard values fail before any work.
  for (const char* shard : {"3/2", "x", "0/2", "1/0", "1/2/3", "1/2x"}) {
    const fs::path bad = folder_ / "bad";
    const Result r = RunInto(config, bad, {"--shard", shard});
    ExpectOneLineError(r, "--shard");
    EXPECT_FALSE(fs::exists(bad / "trials.csv")) << shard;
    EXPECT_FALSE(fs::exists(bad / "journal.jsonl")) << shard;
  }
}

// ---- 4. --check --------------------------------------------------------------------------

// The corruption suite's scores: written by the run, printed by report --robustness against
// any row, and the same from merged shards.
TEST_F(RunCliTest, ACorruptionSuiteRunIsScoredAndItsShardsScoreTheSame) {
  const std::string config = Config(
      R"(, "sweep": [{"key": "perturb.corruption.name", "values": ["clean", "holes", "jpeg"]},
                     {"key": "perturb.corruption.severity", "values": [2, 4]}])",
      "suite.json");
  const fs::path full = folder_ / "full", a = folder_ / "a", b = folder_ / "b", m = folder_ / "m";
  const Result run = RunInto(config, full);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* file : {"robustness.md", "robustness.tex", "robustness.csv",
                           "plots/robustness_recognition_rate_depth_sensor.svg",
                           "plots/robustness_pose_success_rate_light_and_colour.svg"})
    EXPECT_TRUE(fs::exists(full / file)) << file;
  // The plots against the severity, a line per corruption and row, are replaced.
  EXPECT_FALSE(fs::exists(full / "plots" / "recognition_rate_vs_severity.svg"));
  EXPECT_NE(Slurp(full / "report" / "index.html").find("id=\"robustness\""), std::string::npos);

  const Result md = Run({"report", full.string(), "--robustness"});
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_EQ(md.out, Slurp(full / "robustness.md"));
  EXPECT_NE(md.out.find("CE relative to esf"), std::string::npos) << md.out;
  const Result other = Run({"report", full.string(), "--robustness", "--reference", "grsd"});
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_NE(other.out.find("CE relative to grsd"), std::string::npos) << other.out;
  ExpectOneLineError(Run({"report", full.string(), "--robustness", "--reference", "vfh"}),
                     "reference: expected one of the run's rows (esf, grsd), found \"vfh\"");
  ExpectOneLineError(Run({"report", Reference().string(), "--robustness"}),
                     "expected the corruption suite's axes");
  ExpectOneLineError(Run({"report", full.string(), "--reference", "esf"}),
                     "--reference: expected --robustness or --html");

  ASSERT_EQ(RunInto(config, a, {"--shard", "1/2"}).exit_code, 0);
  ASSERT_EQ(RunInto(config, b, {"--shard", "2/2"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(a / "robustness.md"));  // a part of the suite cannot be scored
  const Result merged = Run({"merge", a.string(), b.string(), "--out", m.string(), "--quiet"});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(Slurp(full / "robustness.csv"), Slurp(m / "robustness.csv"));
}

TEST_F(RunCliTest, CheckAgainstBaselines) {
  Reference();  // warm cache
  const std::string config = Config();
  const std::vector<std::string> small = {"--set", "test.count=1"};
  const fs::path base = folder_ / "base";
  ASSERT_EQ(RunInto(config, base, small).exit_code, 0);
  const fs::path baseline = base / "summary.json";
  auto check = [&](const std::string& name, const std::string& baseline_path,
                   const std::vector<std::string>& extra = {}) {
    std::vector<std::string> more = small;
    more.insert(more.end(), {"--check", baseline_path});
    more.insert(more.end(), extra.begin(), extra.end());
    return RunInto(config, folder_ / name, more);
  };
  const Result self = check("self", baseline.string());
  EXPECT_EQ(self.exit_code, 0) << self.out << self.err;

  json doctored = LoadJson(baseline);
  json& row = doctored["rows"][1];
  row["recognition_rate"] = row["recognition_rate"].get<double>() + 0.2;
  const std::string doctored_path = Write("doctored.json", doctored.dump(2));
  const Result fell = check("fell", doctored_path);
  EXPECT_EQ(fell.exit_code, 1) << fell.out << fell.err;
  EXPECT_NE(fell.out.find("check FAILED"), std::string::npos) << fell.out;
  EXPECT_NE(fell.out.find("recognition_rate"), std::string::npos) << fell.out;
  EXPECT_NE(fell.out.find(row["descriptor"].get<std::string>()), std::string::npos) << fell.out;
  EXPECT_NE(fell.out.find("-20.0 pp"), std::string::npos) << fell.out;
  // The results of a failed check are still written.
  EXPECT_TRUE(fs::exists(folder_ / "fell" / "summary.json"));
  // ... and so is the comparison for other CI systems.
  const fs::path junit = folder_ / "ci" / "check.xml", md = folder_ / "ci" / "check.md";
  fs::create_directories(folder_ / "ci");
  const Result reported =
      check("reported", doctored_path, {"--junit", junit.string(), "--summary-md", md.string()});
  EXPECT_EQ(reported.exit_code, 1) << reported.out << reported.err;
  const std::string xml = Slurp(junit);
  EXPECT_NE(xml.find("failures=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<failure message=\"fell by more than 2 pp"), std::string::npos) << xml;
  EXPECT_NE(Slurp(md).find("evalrun check FAILED"), std::string::npos) << Slurp(md);
  ExpectOneLineError(RunInto(config, folder_ / "nojunit", {"--junit", junit.string()}),
                     "--junit and --summary-md: expected --check BASELINE");
  const Result tolerated = check("tolerated", doctored_path, {"--tolerance", "0.5"});
  EXPECT_EQ(tolerated.exit_code, 0) << tolerated.out << tolerated.err;

  json fewer = LoadJson(baseline);
  fewer["rows"].erase(fewer["rows"].begin() + 2);
  const Result missing_row = check("fewer", Write("fewer.json", fewer.dump(2)));
  EXPECT_EQ(missing_row.exit_code, 2) << missing_row.out << missing_row.err;
  EXPECT_NE(missing_row.err.find("fewer.json"), std::string::npos) << missing_row.err;
  // Rows that do not correspond, and rates of the wrong type, are found before any work.
  EXPECT_FALSE(fs::exists(folder_ / "fewer" / "trials.csv"));
  json typed = LoadJson(baseline);
  typed["rows"][3]["pose_success_rate"] = "high";
  const Result wrong_type = check("typed", Write("typed.json", typed.dump(2)));
  ExpectOneLineError(wrong_type, "typed.json: rows[3].pose_success_rate: expected a number");
  EXPECT_FALSE(fs::exists(folder_ / "typed" / "trials.csv"));

  json more = LoadJson(baseline);
  json extra_row = more["rows"][0];
  extra_row["descriptor"] = "vcsh";
  more["rows"].push_back(extra_row);
  const Result extra = check("more", Write("more.json", more.dump(2)));
  EXPECT_EQ(extra.exit_code, 2) << extra.out << extra.err;
  EXPECT_NE(extra.err.find("vcsh"), std::string::npos) << extra.err;
  EXPECT_FALSE(fs::exists(folder_ / "more" / "trials.csv"));

  // A missing baseline fails at once: nothing run, nothing written.
  const auto start = std::chrono::steady_clock::now();
  const Result absent = check("absent", (folder_ / "no_such_baseline.json").string());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ExpectOneLineError(absent, "no_such_baseline.json");
  for (const char* file : {"trials.csv", "summary.json", "manifest.json", "journal.jsonl"})
    EXPECT_FALSE(fs::exists(folder_ / "absent" / file)) << file;
  EXPECT_LT(seconds, 5.0);
  // A bad tolerance too.
  ExpectOneLineError(check("neg", baseline.string(), {"--tolerance", "-0.1"}), "--tolerance");
}

// Intervals, paired tests and planning from the command line.
TEST_F(RunCliTest, PlanPairwiseAndIntervals) {
  const fs::path reference = Reference();
  const Result plan = Run({"plan", Config(), "--from", reference.string(), "--detect", "0.1"});
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  for (const char* part : {"| test cases per condition | 16 ", "| 64 ", "mean per-stage times",
                           "To detect 10.0 points below", "two independent rates"})
    EXPECT_NE(plan.out.find(part), std::string::npos) << part << " in\n" << plan.out;
  ExpectOneLineError(Run({"plan", Config(), "--detect", "2"}), "--detect: expected");
  // A summary another program wrote, with numbers no rate can be: left out, not a crash.
  json odd = LoadJson(reference / "summary.json");
  for (json& row : odd["rows"]) row["recognition_rate"] = 1.5;
  for (json& entry : odd["pairwise"])
    for (json& pair : entry["pairs"]) pair["first_only"] = 1e9;
  const Result odd_plan = Run({"plan", Config(), "--from", Write("odd.json", odd.dump())});
  EXPECT_EQ(odd_plan.exit_code, 0) << odd_plan.err;
  EXPECT_NE(odd_plan.out.find("(the default)"), std::string::npos) << odd_plan.out;
  ExpectOneLineError(Run({"plan", Config(), "--from", (folder_ / "none").string()}), "none");

  const Result pairwise = Run({"report", reference.string(), "--pairwise"});
  ASSERT_EQ(pairwise.exit_code, 0) << pairwise.err;
  EXPECT_NE(pairwise.out.find("pairwise recognition_rate"), std::string::npos) << pairwise.out;
  const Result bounds = Run({"report", reference.string(), "--intervals", "bounds"});
  ASSERT_EQ(bounds.exit_code, 0) << bounds.err;
  EXPECT_NE(bounds.out.find(" ["), std::string::npos) << bounds.out;
  const Result plain = Run({"report", reference.string(), "--intervals", "none"});
  EXPECT_EQ(plain.out.find("±"), std::string::npos) << plain.out;
  ExpectOneLineError(Run({"report", reference.string(), "--intervals", "sd"}),
                     "intervals: expected pm|bounds|none");
}

// Debian's headless Chromium (scripts/setup --tests installs it), or "".
std::string Chromium() {
  for (const char* path : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(path)) return path;
  return "";
}

// Runs Chromium headless on `page` with `what` (--dump-dom, --screenshot=FILE), the flags a
// machine without network needs; stdout to `out`. Its exit code.
int Browse(const std::string& chromium, const fs::path& page, const std::string& what,
           const fs::path& profile, const fs::path& out) {
  const std::string command =
      "timeout 120 " + chromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--window-size=1280,2400 --user-data-dir=" +
      profile.string() + " " + what + " file://" + page.string() + " >" + out.string() +
      " 2>/dev/null";
  return std::system(command.c_str());
}

TEST_F(RunCliTest, HtmlReportIsCompleteAndShowsInABrowser) {
  const fs::path reference = Reference();
  const fs::path page = reference / "report" / "index.html";
  ASSERT_TRUE(fs::exists(page)) << "every run writes its HTML report";
  const std::string html = Slurp(page);
  for (const char* section : {"id=\"context\"", "id=\"summary\"", "id=\"plots\"",
                              "id=\"pipelines\"", "id=\"gallery\"", "id=\"trials\""})
    EXPECT_NE(html.find(section), std::string::npos) << section;
  // Offline: nothing fetched from anywhere.
  for (const char* remote : {"src=\"http", "href=\"http", "<link", "@import", "src=\"//"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;
  // Every gallery image is there: the worst trials of both rows, their pictures on disk.
  size_t images = 0;
  for (size_t at = html.find("<img src=\""); at != std::string::npos;
       at = html.find("<img src=\"", at + 1)) {
    const size_t start = at + 10, end = html.find('"', start);
    const std::string source = html.substr(start, end - start);
    EXPECT_TRUE(fs::exists(reference / "report" / source)) << source;
    ++images;
  }
  EXPECT_GE(images, 2u * 4u);  // at least one trial per row, four pictures each
  // Again on request, elsewhere; a bad request is a one-line error.
  const fs::path again = folder_ / "again";
  const Result report = Run({"report", reference.string(), "--html", "--out", again.string()});
  ASSERT_EQ(report.exit_code, 0) << report.err;
  EXPECT_TRUE(fs::exists(again / "index.html"));
  ExpectOneLineError(Run({"report", (reference / "summary.json").string(), "--html"}),
                     "--html: expected a results folder");
  ExpectOneLineError(Run({"report", reference.string(), "--html", "--gallery", "-1"}), "--gallery");

  const std::string chromium = Chromium();
  if (chromium.empty()) {
    if (std::getenv("EVALRUN_BROWSER_TESTS") != nullptr)
      FAIL()
          << "EVALRUN_BROWSER_TESTS is set but chromium is not installed (scripts/setup --tests)";
    GTEST_SKIP() << "chromium is not installed: scripts/setup --tests installs it";
  }
  // As a person sees it: the script ran (the trial table filled its first page), the plots and
  // tables are in the page.
  ASSERT_EQ(Browse(chromium, page, "--dump-dom", folder_ / "profile", folder_ / "dom.html"), 0);
  const std::string dom = Slurp(folder_ / "dom.html");
  EXPECT_NE(dom.find("64 of 64 trials, page 1 of 1"), std::string::npos) << dom.substr(0, 2000);
  size_t plots = 0;
  for (size_t at = dom.find("<svg"); at != std::string::npos; at = dom.find("<svg", at + 1))
    ++plots;
  EXPECT_EQ(plots, 4u);  // recognition, pose success, rotation, translation vs sigma_mm
  EXPECT_GE(std::count(dom.begin(), dom.end(), '\n'), 100) << "a page, not an error";
  // And not blank: a screenshot of many colours, no single one covering nearly all of it.
  const fs::path shot = folder_ / "shot.png";
  ASSERT_EQ(Browse(chromium, page, "--screenshot=" + shot.string(), folder_ / "profile",
                   folder_ / "shot.log"),
            0);
  const cv::Mat image = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  std::map<uint32_t, size_t> colours;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      ++colours[(uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2]];
    }
  size_t most = 0;
  for (const auto& [colour, count] : colours) most = std::max(most, count);
  EXPECT_GT(colours.size(), 200u);
  EXPECT_LT(static_cast<double>(most) / (image.rows * image.cols), 0.9);
}

// ---- 5. cache ----------------------------------------------------------------------------

TEST_F(RunCliTest, TrainingCacheIsKeyedByWhatTrainingDependsOn) {
  // A private cache and a smaller training grid (one ring).
  const std::string config = Config(R"(, "train": {"sampler": "grid", "azimuth_step_deg": 60,
      "elevation_count": 1}, "test": {"sampler": "random", "count": 1})");
  const fs::path cache = folder_ / "cache";
  auto run = [&](const std::string& name, const std::vector<std::string>& more = {}) {
    std::vector<std::string> arguments = {config,         "--quiet", "--cache",
                                          cache.string(), "--out",   (folder_ / name).string()};
    arguments.insert(arguments.end(), more.begin(), more.end());
    return Run(arguments);
  };
  // from_cache of every summary row, by descriptor.
  auto from_cache = [&](const std::string& name) {
    std::map<std::string, std::set<bool>> by_descriptor;
    const json summary = LoadJson(folder_ / name / "summary.json");
    for (const json& row : summary.at("rows"))
      by_descriptor[row.at("descriptor")].insert(row.at("train").at("from_cache").get<bool>());
    return by_descriptor;
  };
  using Flags = std::map<std::string, std::set<bool>>;
  const Flags all_fresh = {{"esf", {false}}, {"grsd", {false}}};
  const Flags all_cached = {{"esf", {true}}, {"grsd", {true}}};

  const Result first = run("first");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(from_cache("first"), all_fresh);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(cache)) files.push_back(entry.path());
  ASSERT_EQ(files.size(), 2u) << "one database per descriptor (the sweep does not train)";

  const Result second = run("second");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(from_cache("second"), all_cached);
  ExpectSameTrials(folder_ / "first" / "trials.csv", folder_ / "second" / "trials.csv");
  const json views = LoadJson(folder_ / "second" / "summary.json")["rows"][0]["train"]["views"];
  EXPECT_EQ(views, 4 * 6) << "train.views from the cache";

  // Training-relevant: preprocessing retrains both; one descriptor's option retrains it alone.
  const Result normals = run("normals", {"--set", "preprocess.normals.radius=0.006"});
  ASSERT_EQ(normals.exit_code, 0) << normals.err;
  EXPECT_EQ(from_cache("normals"), all_fresh);
  const Result radius = run("radius", {"--set", "descriptors[1].radius=0.03"});
  ASSERT_EQ(radius.exit_code, 0) << radius.err;
  EXPECT_EQ(from_cache("radius"), (Flags{{"esf", {true}}, {"grsd", {false}}}));
  // Test-side only: another perturbation value and another test view count keep the cache.
  const Result perturb = run(
      "perturb", {"--set", R"(sweep=[{"key": "perturb.depth_noise.sigma_mm", "values": [0, 5]}])",
                  "--set", "test.count=2", "--set", "seed=5"});
  ASSERT_EQ(perturb.exit_code, 0) << perturb.err;
  EXPECT_EQ(from_cache("perturb"), all_cached);

  // A truncated cache file is rebuilt with a warning.
  const fs::path victim = files[0];
  const auto size = fs::file_size(victim);
  fs::resize_file(victim, size / 2);
  const Result rebuilt = run("rebuilt");
  ASSERT_EQ(rebuilt.exit_code, 0) << rebuilt.err;
  EXPECT_NE(rebuilt.err.find(victim.filename().string()), std::string::npos) << rebuilt.err;
  const Flags flags = from_cache("rebuilt");
  size_t fresh = 0;
  for (const auto& [descriptor, set] : flags) fresh += set.count(false);
  EXPECT_EQ(fresh, 1u) << "exactly the truncated database is trained again";
  // (Not byte-equal: the file records the training time.)
  EXPECT_GT(fs::file_size(victim), size / 2) << "the rebuilt file is whole again";
  ExpectSameTrials(folder_ / "first" / "trials.csv", folder_ / "rebuilt" / "trials.csv");
  // Garbage in place of a database: the same.
  std::ofstream(victim, std::ios::trunc) << "not a database";
  const Result garbage = run("garbage");
  ASSERT_EQ(garbage.exit_code, 0) << garbage.err;
  EXPECT_NE(garbage.err.find(victim.filename().string()), std::string::npos) << garbage.err;
  EXPECT_GT(fs::file_size(victim), size / 2);
  // --no-cache neither reads nor writes.
  const auto before = fs::last_write_time(victim);
  const Result none = Run({config, "--quiet", "--no-cache", "--out", (folder_ / "none").string()});
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_EQ(from_cache("none"), all_fresh);
  EXPECT_EQ(fs::last_write_time(victim), before);
  // The rebuilt database is a good cache file again.
  const Result again = run("again");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(from_cache("again"), all_cached);
  EXPECT_EQ(again.err, "") << "no warning for an intact cache";
}

// ---- 6. failed trials --------------------------------------------------------------------

TEST_F(RunCliTest, FailedTrialsAreRecordedAndCountAsWrong) {
  Reference();  // warm cache
  // Test views up to 40 m away: the far ones see no object points.
  const fs::path out = folder_ / "far";
  const Result r =
      RunInto(Config(), out, {"--set", "test.distance_range=[0.6,40]", "--set", "test.count=2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto trials = ParseCsv(Slurp(out / "trials.csv"));
  ASSERT_GT(trials.size(), 1u);
  const auto& header = trials[0];
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const size_t status = column("status"), message = column("message"), correct = column("correct"),
               descriptor = column("descriptor"), sigma = column("perturb.depth_noise.sigma_mm"),
               predicted = column("predicted_object");
  ASSERT_LT(message, header.size());
  ASSERT_LT(sigma, header.size());
  // Per (descriptor, sigma): trials, failed, correct as trials.csv has them.
  std::map<std::pair<std::string, std::string>, std::array<size_t, 3>> counts;
  size_t failed = 0;
  for (size_t i = 1; i < trials.size(); ++i) {
    const auto& row = trials[i];
    auto& c = counts[{row[descriptor], row[sigma]}];
    ++c[0];
    if (row[status] == "failed") {
      ++failed;
      ++c[1];
      EXPECT_FALSE(row[message].empty()) << "line " << i + 1;
      EXPECT_EQ(row[correct], "0") << "line " << i + 1;
      EXPECT_TRUE(row[predicted].empty()) << "line " << i + 1;
    }
    if (row[correct] == "1") ++c[2];
  }
  EXPECT_GT(failed, 0u) << "no failed trial: the test views are not far enough";
  bool mixed = false;
  const json summary = LoadJson(out / "summary.json");
  for (const json& row : summary.at("rows")) {
    const std::string s = row.at("condition").at("perturb.depth_noise.sigma_mm").dump();
    const auto& c = counts[{row.at("descriptor").get<std::string>(), s}];
    EXPECT_EQ(row.at("n_trials").get<size_t>(), c[0]) << row.dump();
    EXPECT_EQ(row.at("n_failed").get<size_t>(), c[1]) << row.dump();
    EXPECT_DOUBLE_EQ(row.at("recognition_rate").get<double>(),
                     static_cast<double>(c[2]) / static_cast<double>(c[0]))
        << "failed trials must count as wrong, in the denominator: " << row.dump();
    mixed |= c[1] > 0 && c[1] < c[0] && c[2] > 0;
  }
  EXPECT_TRUE(mixed) << "no row mixes failed and correct trials";
}

TEST_F(RunCliTest, EveryTestViewEmptyIsStillARun) {
  Reference();
  const fs::path out = folder_ / "gone";
  const Result r =
      RunInto(Config(), out, {"--set", "test.distance_range=[50,60]", "--set", "test.count=1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = LoadJson(out / "summary.json");
  for (const json& row : summary.at("rows")) {
    EXPECT_EQ(row.at("n_failed"), row.at("n_trials")) << row.dump();
    EXPECT_EQ(row.at("recognition_rate").get<double>(), 0.0) << row.dump();
    EXPECT_EQ(row.at("pose_success_rate").get<double>(), 0.0) << row.dump();
  }
}

// ---- 7. output files ---------------------------------------------------------------------

TEST_F(RunCliTest, RunWritesTheDesignedFiles) {
  const fs::path out = Reference();
  for (const char* file :
       {"trials.csv", "summary.json", "summary.md", "summary.tex", "manifest.json"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_FALSE(fs::exists(out / "journal.jsonl"));
  size_t svgs = 0;
  if (fs::exists(out / "plots"))
    for (const auto& entry : fs::directory_iterator(out / "plots")) {
      if (entry.path().extension() != ".svg") continue;
      ++svgs;
      EXPECT_NE(Slurp(entry.path()).find("<svg"), std::string::npos) << entry.path();
    }
  EXPECT_GE(svgs, 2u) << "recognition rate and pose error against the sweep axis";
  // No temporary files left behind by atomic writes.
  for (const auto& entry : fs::recursive_directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();

  // trials.csv: DESIGN.md's columns, in that order.
  const auto trials = ParseCsv(Slurp(out / "trials.csv"));
  ASSERT_FALSE(trials.empty());
  const std::vector<std::string> designed = {"descriptor",       "perturb.depth_noise.sigma_mm",
                                             "object",           "view",
                                             "predicted_object", "correct",
                                             "rot_err_deg",      "trans_err_mm",
                                             "add_mm",           "pose_ok",
                                             "t_render_ms",      "t_feature_ms",
                                             "t_match_ms",       "t_pose_ms",
                                             "status",           "message"};
  auto at = trials[0].begin();
  for (const std::string& column : designed) {
    const auto found = std::find(at, trials[0].end(), column);
    ASSERT_NE(found, trials[0].end()) << column << " missing or out of order";
    at = found;
  }
  for (size_t i = 1; i < trials.size(); ++i) ASSERT_EQ(trials[i].size(), trials[0].size()) << i;

  // summary.json: DESIGN.md's keys per row.
  const json summary = LoadJson(out / "summary.json");
  EXPECT_EQ(summary.at("experiment"), "run_small");
  ASSERT_EQ(summary.at("rows").size(), 4u);
  for (const json& row : summary.at("rows")) {
    for (const char* key :
         {"descriptor", "condition", "n_trials", "recognition_rate", "pose_success_rate",
          "rot_err_deg", "trans_err_mm", "add_mm", "time_ms", "train"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_TRUE(row.at("condition").contains("perturb.depth_noise.sigma_mm")) << row.dump();
    EXPECT_EQ(row.at("n_trials"), 16);
    for (const char* key : {"rot_err_deg", "trans_err_mm"})
      for (const char* stat : {"mean", "median", "rmse"})
        EXPECT_TRUE(row.at(key).contains(stat)) << key << "." << stat;
    for (const char* stat : {"mean", "median"}) EXPECT_TRUE(row.at("add_mm").contains(stat));
    for (const char* stage : {"feature", "match", "pose", "render"})
      for (const char* stat : {"mean", "median", "p95"})
        EXPECT_TRUE(row.at("time_ms").at(stage).contains(stat)) << stage << "." << stat;
    EXPECT_EQ(row.at("train").at("views"), 4 * 18);
    EXPECT_TRUE(row.at("train").contains("seconds"));
    const double rate = row.at("recognition_rate").get<double>();
    EXPECT_GE(rate, 0.0);
    EXPECT_LE(rate, 1.0);
  }
  // The clean condition of this easy experiment is recognised well (sanity, not a benchmark).
  EXPECT_GE(summary["rows"][0]["recognition_rate"].get<double>(), 0.5);

  const json manifest = LoadJson(out / "manifest.json");
  for (const char* key : {"config", "config_hash", "threads"})
    EXPECT_TRUE(manifest.contains(key)) << key;
  EXPECT_EQ(manifest.at("config_hash"), summary.at("config_hash"));
  EXPECT_EQ(manifest.at("trials"), 64);

  // evalrun report.
  const Result latex = Run({"report", out.string(), "--format", "latex"});
  ASSERT_EQ(latex.exit_code, 0) << latex.err;
  for (const char* rule : {"\\toprule", "\\midrule", "\\bottomrule", "\\begin{tabular}"})
    EXPECT_NE(latex.out.find(rule), std::string::npos) << rule << " in " << latex.out;
  EXPECT_NE(latex.out.find("esf"), std::string::npos) << latex.out;
  const Result csv = Run({"report", out.string(), "--format", "csv"});
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  const auto table = ParseCsv(csv.out);
  ASSERT_EQ(table.size(), 3u) << csv.out;     // header + 2 descriptors
  EXPECT_EQ(table[0].size(), 3u) << csv.out;  // descriptor + 2 sweep values
  EXPECT_EQ(table[1][0], "esf") << csv.out;
  EXPECT_EQ(table[2][0], "grsd") << csv.out;
  const Result md = Run({"report", out.string()});
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_NE(md.out.find("| esf"), std::string::npos) << md.out;
  EXPECT_EQ(Run({"report", out.string(), "--format", "bogus"}).exit_code, 2);
  EXPECT_EQ(Run({"report", (folder_ / "nowhere").string()}).exit_code, 2);
  // evalrun report --confusion: every trial lands in one cell of its pipeline's matrix.
  const Result confusion = Run({"report", out.string(), "--confusion", "--format", "csv"});
  ASSERT_EQ(confusion.exit_code, 0) << confusion.err;
  const auto cells = ParseCsv(confusion.out);
  ASSERT_GE(cells.size(), 2u) << confusion.out;
  EXPECT_EQ(cells[0].back(), "count");
  int counted = 0;
  for (size_t r = 1; r < cells.size(); ++r) counted += std::stoi(cells[r].back());
  EXPECT_EQ(counted, 64);  // the manifest's trials
  const Result summary_file = Run({"report", (out / "summary.json").string(), "--confusion"});
  EXPECT_EQ(summary_file.exit_code, 2);
  EXPECT_NE(summary_file.err.find("--confusion: expected a results folder"), std::string::npos)
      << summary_file.err;
}

// ---- 8. bad input ------------------------------------------------------------------------

TEST_F(RunCliTest, BadDescriptorsAndSweepsAreOneLineErrors) {
  const fs::path out = folder_ / "out";
  auto run = [&](const std::string& name, const std::string& extra) {
    return RunInto(Config(extra, name), out);
  };
  const Result unknown = run("unknown.json", R"(, "descriptors": [{"type": "sift"}])");
  ExpectOneLineError(unknown, "unknown.json");
  EXPECT_NE(unknown.err.find("descriptors[0]"), std::string::npos) << unknown.err;
  for (const char* known : {"esf", "grsd", "ourcvfh"})
    EXPECT_NE(unknown.err.find(known), std::string::npos) << known << " in " << unknown.err;

  const Result negative =
      run("negative.json",
          R"(, "sweep": [{"key": "perturb.depth_noise.sigma_mm", "values": [0, -1]}])");
  ExpectOneLineError(negative, "sweep[0]");
  EXPECT_NE(negative.err.find("negative.json"), std::string::npos) << negative.err;
  EXPECT_NE(negative.err.find("sigma_mm"), std::string::npos) << negative.err;
  const Result no_key =
      run("no_key.json", R"(, "sweep": [{"key": "test.no_such_key", "values": [1, 2]}])");
  ExpectOneLineError(no_key, "sweep[0]");
  EXPECT_NE(no_key.err.find("no_such_key"), std::string::npos) << no_key.err;
  const Result no_type =
      run("no_type.json", R"(, "sweep": [{"key": "perturb.no_such_type.x", "values": [1]}])");
  ExpectOneLineError(no_type, "sweep[0]");
  const Result empty = run("empty.json", R"(, "sweep": [{"key": "test.count", "values": []}])");
  ExpectOneLineError(empty, "sweep[0]");

  const Result twice =
      run("twice.json", R"(, "descriptors": [{"type": "esf"}, {"type": "grsd"}, {"type": "esf"}])");
  ExpectOneLineError(twice, "twice.json");
  EXPECT_NE(twice.err.find("descriptors[2]"), std::string::npos) << twice.err;
  EXPECT_NE(twice.err.find("label"), std::string::npos) << twice.err;
  const Result threads = RunInto(Config(), out, {"--threads", "-1"});
  ExpectOneLineError(threads, "--threads");
  // None of the refused runs wrote results.
  ExpectOneLineError(run("unknown2.json", R"(, "descriptors": [{"type": "sift"}])"), "sift");
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
  EXPECT_FALSE(fs::exists(out / "journal.jsonl"));
}

// `evalrun show` re-creates exactly the view a trial saw (same seeds, same perturbation): the
// same bytes as the run's own output.write_views files, with one pose overlay per row.
TEST_F(RunCliTest, ShowRecreatesTheViewATrialSaw) {
  const fs::path out = folder_ / "run";
  const Result r =
      RunInto(Config(R"(, "output": {"write_views": true})"), out, {"--set", "test.count=2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 2 conditions x 4 objects x 2 views: trial 13 is the 3 mm condition's cylinder, view 1.
  const fs::path written = out / "views" / "c1" / "cylinder_yellow" / "test_0001";
  ASSERT_TRUE(fs::exists(written / "depth.png")) << written;
  const fs::path shown = folder_ / "shown";
  const Result show = Run({"show", out.string(), "13", "--out", shown.string()});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  for (const char* file : {"depth.png", "rgb.png", "mask.png", "cloud.pcd"}) {
    const std::string original = Slurp(written / file);
    ASSERT_FALSE(original.empty()) << file;
    EXPECT_TRUE(original == Slurp(shown / file)) << file << " differs from the run's own";
  }
  for (const char* overlay : {"overlay_esf.png", "overlay_grsd.png"})
    EXPECT_GT(fs::file_size(shown / overlay), 1000u) << overlay;
  EXPECT_NE(show.out.find("esf: predicted"), std::string::npos) << show.out;
  // Another trial's view is another picture: the comparison above could fail.
  const Result other = Run({"show", out.string(), "12", "--out", (folder_ / "other").string()});
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_FALSE(Slurp(written / "depth.png") == Slurp(folder_ / "other" / "depth.png"));

  ExpectOneLineError(Run({"show", out.string(), "16", "--out", shown.string()}), "trial");
  ExpectOneLineError(Run({"show", (folder_ / "nothing").string(), "1"}), "manifest.json");
}

// A wall-clock cap is the user's choice only, and then the manifest and the log say so.
TEST_F(RunCliTest, AWallClockCapIsRecordedAndWarned) {
  const Result r = RunInto(Config(), folder_ / "out",
                           {"--set", "pose.refine.max_time_ms=5000", "--set", "test.count=1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json caps = LoadJson(folder_ / "out" / "manifest.json").at("wall_clock_caps");
  ASSERT_EQ(caps.size(), 2u) << caps;  // one per row (esf, grsd)
  EXPECT_NE(caps[0].get<std::string>().find("descriptors[0].pose.refine.max_time_ms = 5000"),
            std::string::npos)
      << caps;
  EXPECT_NE(r.err.find("wall-clock cap"), std::string::npos) << r.err;
}

// Names that become path components (name, label, object id) cannot reach outside the results
// folder (issue 19: a label "x/../../victim/keep" overwrote a file outside --out).
TEST_F(RunCliTest, NamesCannotWriteOutsideTheResultsFolder) {
  const fs::path victim = folder_ / "victim";
  fs::create_directories(victim / "work" / "results");
  std::ofstream(victim / "keep-test.csv") << "original\n";
  std::ofstream(victim / "work" / "summary.md") << "original\n";
  auto unchanged = [&] {
    EXPECT_EQ(Slurp(victim / "keep-test.csv"), "original\n");
    EXPECT_EQ(Slurp(victim / "work" / "summary.md"), "original\n");
    EXPECT_EQ(
        std::distance(fs::recursive_directory_iterator(victim), fs::recursive_directory_iterator()),
        4);  // work, work/results and the two files: nothing new anywhere
  };
  const fs::path out = folder_ / "out";  // --out itself may be made; nothing else
  const Result label = RunInto(
      Config(R"(, "descriptors": [{"type": "esf", "label": "x/../../../../keep"}])", "label.json"),
      out);
  ExpectOneLineError(label, "descriptors[0].label");
  EXPECT_NE(label.err.find("file name"), std::string::npos) << label.err;
  unchanged();

  // "name": ".." with the default folder results/<name>, run from victim/work.
  const std::string dotdot = Config(R"(, "name": "..")", "dotdot.json");
  const fs::path err = folder_ / "dotdot_err.txt";
  const pid_t pid = Spawn({dotdot, "--quiet", "--cache", SuiteCache()}, folder_ / "dotdot_out.txt",
                          err, victim / "work");
  ASSERT_GT(pid, 0);
  Result name;
  name.exit_code = Wait(pid);
  name.err = Slurp(err);
  ExpectOneLineError(name, "name");
  unchanged();
  ExpectOneLineError(RunInto(Config(), out, {"--set", "name=."}), "name");

  // An object id of a dataset manifest.
  const std::string dataset = Write("dots.json", R"({"name": "dots", "objects": [
      {"id": "..", "shape": "sphere", "radius": 0.05, "color": [255, 0, 0]}]})");
  const Result id = RunInto(Config(), out, {"--set", "dataset=" + dataset, "--set", "objects=[]"});
  ExpectOneLineError(id, "objects[0].id");
  unchanged();
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
}

// ---- 9. hostile input ---------------------------------------------------------------------

// Every one of these is a one-line error with exit 2 that writes nothing: not a crash (exit 3
// or a signal), not a hang, not an exhausted machine.
TEST_F(RunCliTest, HostileInputIsAOneLineErrorThatWritesNothing) {
  const fs::path out = folder_ / "out";
  auto refused = [&](const Result& r, const std::string& fragment) {
    ExpectOneLineError(r, fragment);
    EXPECT_FALSE(fs::exists(out / "trials.csv"));
    EXPECT_FALSE(fs::exists(out / "journal.jsonl"));
  };
  const std::string config = Config();
  auto with = [&](const std::string& name, const std::string& extra) {
    return RunInto(Config(extra, name), out);
  };
  // Parsing: bombs, overflow, duplicate keys, a pipe.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    bomb += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 9; ++i) bomb += (i ? ", *a" : "*a") + std::to_string(level - 1);
    bomb += "]\n";
  }
  refused(RunInto(Write("bomb.yaml", bomb), out), "bomb.yaml: expected at most 1000000 values");
  const std::string deep = std::string(30000, '[') + std::string(30000, ']');
  refused(RunInto(Write("deep.json", "{\"x\": " + deep + "}"), out), "levels of nesting");
  refused(RunInto(config, out, {"--set", "perturb=" + deep}), "--set perturb");
  refused(RunInto(Write("big.json", "{\"seed\": 1e999}"), out), "big.json: number overflow");
  refused(RunInto(config, out, {"--set", "seed=1e999"}), "--set seed: number overflow");
  refused(RunInto(config, out, {"--set", "descriptors[99999999999999999999].x=1"}),
          "item 99999999999999999999 is out of range");
  std::string dup = ConfigText();
  dup.insert(dup.rfind('}'), R"(, "seed": 1, "seed": 2)");
  refused(RunInto(Write("dup.json", dup), out), "the top level: duplicate key 'seed'");
  const std::string fifo = (folder_ / "pipe.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(RunInto(fifo, out), "pipe.json: expected a regular file");
  // The command line.
  refused(RunInto(config, out, {"--threads", "100000"}), "--threads: expected 0..");
  const Result abc = RunInto(config, out, {"--threads", "abc"});
  refused(abc, "error: command line: ");
  EXPECT_EQ(abc.err.rfind("error: ", 0), 0u) << abc.err;
  // Sweeps: keys read once per run, repeated values, plans above the limits.
  for (const char* key : {"seed", "dataset", "name", "camera.width", "descriptors[0].type"}) {
    const Result r =
        with(std::string("fixed_") + key + ".json",
             std::string(R"(, "sweep": [{"key": ")") + key + R"(", "values": [1, 2]}])");
    refused(r, "sweep[0].key: expected a key that can vary per condition");
    EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
  }
  refused(with("repeat.json",
               R"(, "sweep": [{"key": "perturb.depth_noise.sigma_mm", "values": [0, 2, 2.0]}])"),
          "sweep[0].values[2]: expected distinct values, found 2.0 twice");
  refused(RunInto(config, out, {"--set", "limits.max_conditions=1"}), "limits.max_conditions = 1");
  const Result trials = RunInto(config, out, {"--set", "limits.max_trials=10"});
  refused(trials,
          "limits.max_trials: expected a plan of at most 10 trials, found 32 (16 test "
          "cases x 2 rows) in the first 1 of 2 conditions");
  refused(RunInto(config, out, {"--set", "camera.width=16384", "--set", "camera.height=16384"}),
          "camera: expected at most limits.max_camera_pixels");
  // render
  const Result nan = Run({"render", "--dataset", EVALRUN_SOURCE_DIR "/datasets/quickstart.json",
                          "--object", "sphere_red", "--azimuth", "nan", "--out", out.string()});
  refused(nan, "--azimuth: expected a finite number");
  EXPECT_FALSE(fs::exists(out / "rgb.png"));
}

// A run takes the results folder for itself: a second one into it is refused, naming the
// holder, until the first is done.
TEST_F(RunCliTest, ASecondRunIntoABusyFolderIsRefused) {
  const fs::path out = folder_ / "out";
  fs::create_directories(out);
  const int fd = ::open((out / ".evalrun.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string holder = "pid 4242 on testhost\n";
  ASSERT_EQ(::write(fd, holder.data(), holder.size()), static_cast<ssize_t>(holder.size()));
  const std::string config = Config();
  const Result busy = RunInto(config, out, {"--set", "test.count=1"});
  ExpectOneLineError(busy, "another evalrun is writing this folder (pid 4242 on testhost)");
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
  ::close(fd);  // the first run ends
  const Result after = RunInto(config, out, {"--set", "test.count=1"});
  EXPECT_EQ(after.exit_code, 0) << after.err;
  EXPECT_TRUE(fs::exists(out / "trials.csv"));
}

// --resume continues only the run the journal names: same config and same inputs (the
// objects' contents); and never replaces a finished run of another config.
TEST_F(RunCliTest, ResumeRefusesChangedInputsAndAnotherConfigsRun) {
  const std::string manifest_text = R"({"name": "one", "objects": [
      {"id": "sphere_red", "shape": "sphere", "radius": 0.05, "color": [255, 0, 0]},
      {"id": "cube_green", "shape": "box", "extent": [0.08, 0.08, 0.08], "color": [0, 255, 0]}]})";
  const std::string dataset = Write("one.json", manifest_text);
  const std::string config =
      Config(R"(, "dataset": ")" + dataset + R"(", "objects": [], "test": {"count": 1})", "c.json");
  const fs::path done = folder_ / "done";
  ASSERT_EQ(RunInto(config, done).exit_code, 0);
  const json manifest = LoadJson(done / "manifest.json");
  ASSERT_TRUE(manifest.contains("inputs_hash"));
  const json header{{"config_hash", manifest["config_hash"]},
                    {"inputs_hash", manifest["inputs_hash"]},
                    {"shard", "1/1"},
                    {"test_cases", manifest["test_cases_total"]}};
  auto unfinished = [&](const std::string& name) {
    const fs::path folder = folder_ / name;
    fs::create_directories(folder);
    std::ofstream(folder / "journal.jsonl") << header.dump() << "\n";
    return folder;
  };
  const fs::path same = unfinished("same");
  const Result resumed = RunInto(config, same, {"--resume"});
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  ExpectSameTrials(done / "trials.csv", same / "trials.csv");

  // The mesh changed (here: a colour) since the journal was begun.
  Write("one.json",
        std::string(manifest_text).replace(manifest_text.find("255, 0, 0"), 9, "250, 0, 0"));
  const fs::path edited = unfinished("edited");
  const Result changed = RunInto(config, edited, {"--resume"});
  ExpectOneLineError(changed, "journal.jsonl: inputs_hash: expected");
  EXPECT_EQ(Slurp(edited / "journal.jsonl"), header.dump() + "\n");
  EXPECT_FALSE(fs::exists(edited / "trials.csv"));

  // A finished folder of another config.
  Write("one.json", manifest_text);
  const std::string before = Slurp(done / "trials.csv");
  const Result other = RunInto(config, done, {"--resume", "--set", "seed=3"});
  ExpectOneLineError(other, "manifest.json: config_hash: expected");
  EXPECT_EQ(Slurp(done / "trials.csv"), before);
}

// A full disk (here: a file-size limit) while appending the journal is bad luck, not a bug:
// exit 2 naming the journal, and the test cases written before stay for --resume.
TEST_F(RunCliTest, AJournalThatCannotGrowIsAnErrorThatKeepsItsLines) {
  const std::string config = Config();
  const fs::path out = folder_ / "out";
  const std::string command = "ulimit -f 16; trap '' XFSZ; exec '" + Binary() + "' '" + config +
                              "' --quiet --no-cache --threads 1 --out '" + out.string() + "'";
  const fs::path err = folder_ / "full_err.txt";
  std::vector<char*> argv;
  std::string sh = "/bin/sh", flag = "-c", text = command;
  argv = {sh.data(), flag.data(), text.data(), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  Result full;
  full.exit_code = Wait(pid);
  full.err = Slurp(err);
  ExpectOneLineError(full, "journal.jsonl: cannot append to the journal: File too large");
  // Every complete line is a test case a resume keeps.
  std::ifstream journal(out / "journal.jsonl");
  std::string line;
  size_t complete = 0;
  while (std::getline(journal, line)) complete += !json::parse(line, nullptr, false).is_discarded();
  EXPECT_GE(complete, 2u);  // the header and at least one test case
  EXPECT_FALSE(fs::exists(out / "trials.csv"));
}

}  // namespace
}  // namespace evalrun
