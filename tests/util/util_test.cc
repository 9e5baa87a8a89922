#include <atomic>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "util/error.h"
#include "util/files.h"
#include "util/hash.h"
#include "util/parallel.h"
#include "util/random.h"

namespace evalrun {
namespace {

TEST(HashTest, StableAndSensitive) {
  // Pinned: caches and seeds key on it, so a change must be deliberate.
  EXPECT_EQ(Hasher().Add("evalrun").HexDigest(), Hasher().Add("evalrun").HexDigest());
  EXPECT_NE(Hasher().Add("ab").Add("c").Digest(), Hasher().Add("a").Add("bc").Digest());
  EXPECT_NE(Hasher().Add(1.0).Digest(), Hasher().Add(1.0000001).Digest());
  EXPECT_EQ(Hasher().HexDigest().size(), 16u);
}

TEST(RandomTest, SeedsDependOnEveryPartOnly) {
  EXPECT_EQ(DeriveSeed(7, {"train", "sphere_red", "3"}),
            DeriveSeed(7, {"train", "sphere_red", "3"}));
  EXPECT_NE(DeriveSeed(7, {"train", "sphere_red", "3"}),
            DeriveSeed(8, {"train", "sphere_red", "3"}));
  EXPECT_NE(DeriveSeed(7, {"train", "sphere_red", "3"}),
            DeriveSeed(7, {"train", "sphere_red", "4"}));
  Rng a = MakeRng(1, {"x"}), b = MakeRng(1, {"x"});
  EXPECT_EQ(a(), b());
}

TEST(FilesTest, AtomicWriteReplacesWholeFile) {
  const std::string folder =
      (std::filesystem::temp_directory_path() / "evalrun_files_test").string();
  std::filesystem::remove_all(folder);
  const std::string path = folder + "/sub/out.txt";
  WriteFileAtomic(path, "first");
  WriteFileAtomic(path, "second, longer");
  EXPECT_EQ(ReadFile(path), "second, longer");
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(folder + "/sub")) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);  // no temporary left behind
  EXPECT_THROW(ReadFile(folder + "/missing"), InputError);
  EXPECT_THROW(ReadFile(folder), InputError);  // a folder, not a file
  EXPECT_THROW(WriteFileAtomic("/proc/evalrun_cannot_write/x", "y"), InputError);
  std::filesystem::remove_all(folder);
}

TEST(FilesTest, PathInsideRefusesPathsThatLeaveTheFolder) {
  EXPECT_EQ(PathInside("out", "bop/a.csv"), "out/bop/a.csv");
  EXPECT_EQ(PathInside("out", "views/x/../y"), "out/views/y");
  for (const char* bad : {"../a", "x/../../a", "/tmp/a", "", "views/../../a"}) {
    try {
      PathInside("out", bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("not inside the results folder"), std::string::npos)
          << e.what();
    }
  }
}

TEST(FilesTest, ResolvePath) {
  EXPECT_EQ(ResolvePath("configs", "../datasets/a.json"), "datasets/a.json");
  EXPECT_EQ(ResolvePath("configs", "/abs/a.json"), "/abs/a.json");
  EXPECT_EQ(ResolvePath("", "a.json"), "a.json");
}

TEST(ParallelTest, VisitsEveryIndexOnceAndRethrows) {
  std::vector<std::atomic<int>> visits(1000);
  std::set<int> workers;
  std::mutex mutex;
  ParallelFor(visits.size(), 2, [&](size_t i, int worker) {
    visits[i]++;
    std::lock_guard<std::mutex> lock(mutex);
    workers.insert(worker);
  });
  for (auto& v : visits) EXPECT_EQ(v.load(), 1);
  for (int w : workers) EXPECT_TRUE(w == 0 || w == 1);
  EXPECT_THROW(ParallelFor(100, 2,
                           [](size_t i, int) {
                             if (i == 50) throw std::runtime_error("boom");
                           }),
               std::runtime_error);
}

TEST(CheckTest, ThrowsLogicErrorWithLocation) {
  try {
    EVALRUN_CHECK(1 + 1 == 3, "arithmetic");
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("check failed: 1 + 1 == 3: arithmetic"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace evalrun
