// The CI accuracy gate must bite: configs/ci.json with one descriptor broken on purpose (its
// row computed by another, colour- and noise-weaker descriptor) fails the check against the
// committed baseline with exit 1, and the unbroken run passes it.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace evalrun {
namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string out;
};

Result Evalrun(const std::string& arguments, const fs::path& folder) {
  const fs::path out = folder / "stdout.txt";
  const std::string command = std::string("cd ") + EVALRUN_SOURCE_DIR + " && " +
                              EVALRUN_BINARY_DIR + "/evalrun " + arguments + " >" + out.string() +
                              " 2>&1";
  const int status = std::system(command.c_str());
  Result result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  result.out = text.str();
  return result;
}

TEST(CiGateTest, ABrokenDescriptorFailsTheCheckAndTheRealOnePasses) {
  const fs::path folder = fs::temp_directory_path() / "evalrun_ci_gate";
  fs::remove_all(folder);
  fs::create_directories(folder);
  // The project's own cache (results/.cache): the gate scripts/test runs afterwards reuses it.
  const std::string common = "configs/ci.json --quiet --check results/baselines/ci.json";
  const Result good = Evalrun(common + " --out " + (folder / "good").string(), folder);
  EXPECT_EQ(good.exit_code, 0) << good.out;
  EXPECT_NE(good.out.find("none fell"), std::string::npos) << good.out;

  // "esf" computed by GRSD: the row still corresponds to the baseline's, its rates do not.
  const Result broken =
      Evalrun(common + " --out " + (folder / "broken").string() +
                  " --set 'descriptors[0]={\"type\": \"grsd\", \"label\": \"esf\"}'",
              folder);
  EXPECT_EQ(broken.exit_code, 1) << broken.out;
  EXPECT_NE(broken.out.find("check FAILED"), std::string::npos) << broken.out;
  EXPECT_NE(broken.out.find("esf"), std::string::npos) << broken.out;
  fs::remove_all(folder);
}

}  // namespace
}  // namespace evalrun
