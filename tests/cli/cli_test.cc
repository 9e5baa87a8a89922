// End-to-end tests of the evalrun binary: exit codes, one-line errors, files written.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_config.h"

namespace evalrun {
namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              (std::string("evalrun_cli_") +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  Result Run(const std::string& arguments) {
    const fs::path out = folder_ / "stdout.txt", err = folder_ / "stderr.txt";
    const std::string command = std::string(EVALRUN_BINARY_DIR) + "/evalrun " + arguments + " >" +
                                out.string() + " 2>" + err.string();
    const int status = std::system(command.c_str());
    Result r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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
  // A small config over the repository's primitives; `extra` members replace its own.
  std::string SmallConfig(const std::string& name, const std::string& extra = "") {
    return Write(
        name,
        WithMembers(std::string(R"({"name": "cli_small", "dataset": ")") + EVALRUN_SOURCE_DIR +
                        R"(/datasets/primitives49.json", "objects": ["sphere_red", "cube_blue"],
                 "train": {"sampler": "grid", "azimuth_step_deg": 90, "elevation_count": 2},
                 "test": {"sampler": "random", "count": 3}})",
                    extra));
  }
  fs::path folder_;
};

void ExpectOneLineError(const Result& r, const std::string& fragment) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(CliTest, MalformedConfigIsExitTwoNamingTheFile) {
  const std::string path = Write("broken.json", "{\"name\": \"x\",\n  \"dataset\": }");
  ExpectOneLineError(Run(path), "broken.json: ");
}

TEST_F(CliTest, UnknownKeyWrongTypeAndRangeNameTheKey) {
  ExpectOneLineError(Run(SmallConfig("a.json", R"(, "camera": {"widht": 320})")),
                     "a.json: camera.widht: unknown key");
  ExpectOneLineError(Run(SmallConfig("b.json", R"(, "seed": "one")")),
                     "b.json: seed: expected an integer, found \"one\"");
  ExpectOneLineError(Run(SmallConfig("c.json", R"(, "camera": {"fx": -1})")),
                     "c.json: camera.fx: expected a positive number, found -1");
  ExpectOneLineError(
      Run(SmallConfig("d.json") + " --set test.sampler=spiral"),
      "--set: test.sampler: expected one of grid, fibonacci, random, surface, found \"spiral\"");
}

TEST_F(CliTest, UnknownObjectAndMissingDatasetAreExitTwo) {
  ExpectOneLineError(Run(SmallConfig("o.json") + " --set 'objects=[\"sphere_pink\"]'"),
                     "sphere_pink");
  ExpectOneLineError(Run(SmallConfig("m.json") + " --set dataset=/nonexistent/manifest.json"),
                     "/nonexistent/manifest.json");
}

TEST_F(CliTest, BrokenMeshInManifestIsExitTwoNamingTheMesh) {
  Write("data/broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  const std::string manifest =
      Write("data/manifest.json",
            R"({"name": "broken", "objects": [{"id": "thing", "file": "broken.obj"}]})");
  const std::string config =
      Write("broken_mesh.json", R"({"name": "x", "dataset": ")" + manifest + "\"}");
  ExpectOneLineError(Run(config), "broken.obj");
}

TEST_F(CliTest, FailedRunLosesNoEarlierResults) {
  const fs::path out = folder_ / "results";
  fs::create_directories(out);
  std::ofstream(out / "manifest.json") << "earlier";
  const Result r =
      Run(SmallConfig("bad.json", R"(, "camera": {"width": 0})") + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Slurp(out / "manifest.json"), "earlier");
}

TEST_F(CliTest, RunWritesResultsIdenticalForAnyThreadCount) {
  const std::string config = SmallConfig("run.json");
  const Result one = Run(config + " --quiet --threads 1 --out " + (folder_ / "t1").string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const Result two = Run(config + " --quiet --threads 2 --out " + (folder_ / "t2").string());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(one.out.find("sphere_red"), std::string::npos) << one.out;
  for (const char* file : {"manifest.json", "views.csv", "catalog.json", "catalog.md"})
    EXPECT_TRUE(fs::exists(folder_ / "t1" / file)) << file;
  // 2 objects x (8 grid + 3 random) views, plus the header.
  auto strip_times = [](const std::string& csv) {
    std::stringstream in(csv), out;
    std::string line;
    while (std::getline(in, line)) {
      // The last three columns are timings.
      for (int i = 0; i < 3; ++i) line = line.substr(0, line.rfind(','));
      out << line << "\n";
    }
    return out.str();
  };
  const std::string csv1 = Slurp(folder_ / "t1" / "views.csv");
  EXPECT_EQ(std::count(csv1.begin(), csv1.end(), '\n'), 1 + 2 * (8 + 3));
  EXPECT_EQ(strip_times(csv1), strip_times(Slurp(folder_ / "t2" / "views.csv")));
  const auto manifest = nlohmann::json::parse(Slurp(folder_ / "t1" / "manifest.json"));
  EXPECT_EQ(manifest["experiment"], "cli_small");
  EXPECT_EQ(manifest["threads"], 1);
  EXPECT_EQ(manifest["config"]["camera"]["fx"], 525.0);
  EXPECT_FALSE(manifest["config_hash"].get<std::string>().empty());
}

TEST_F(CliTest, PerturbationsApplyToTestViewsOnly) {
  const std::string config =
      SmallConfig("perturbed.json", R"(, "perturb": [{"type": "occlusion", "fraction": 0.3}])");
  const Result r = Run(config + " --quiet --out " + (folder_ / "p").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::stringstream csv(Slurp(folder_ / "p" / "views.csv"));
  std::string line;
  std::getline(csv, line);
  int test_rows = 0, train_rows = 0;
  while (std::getline(csv, line)) {
    const bool is_test = line.find(",test,") != std::string::npos;
    const size_t at = line.find("occlusion.fraction=");
    EXPECT_EQ(is_test, at != std::string::npos) << line;
    if (at != std::string::npos) {  // the achieved fraction, recorded per view
      EXPECT_NEAR(std::stod(line.substr(at + 19)), 0.3, 0.01) << line;
    }
    (is_test ? test_rows : train_rows)++;
  }
  EXPECT_EQ(test_rows, 2 * 3);
  EXPECT_EQ(train_rows, 2 * 8);
  // A bad perturbation is rejected before any work, naming the key.
  ExpectOneLineError(Run(SmallConfig("bad_perturb.json",
                                     R"(, "perturb": [{"type": "occlusion", "fraction": 2}])")),
                     "bad_perturb.json: perturb[0].fraction: expected a value in");
}

TEST_F(CliTest, RenderWritesTheViewFiles) {
  const fs::path out = folder_ / "view";
  const Result r =
      Run(std::string("render --dataset ") + EVALRUN_SOURCE_DIR +
          "/datasets/primitives49.json --object sphere_red --azimuth 30 --elevation 20 "
          "--distance 0.6 --out " +
          out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"rgb.png", "depth.png", "mask.png", "cloud.pcd", "view.json"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  const auto view = nlohmann::json::parse(Slurp(out / "view.json"));
  EXPECT_EQ(view["width"], 640);
  EXPECT_EQ(view["K"][0], 525.0);
  EXPECT_EQ(view["object"], "sphere_red");
  // The object origin sits 0.6 m in front of the camera.
  EXPECT_NEAR(view["cam_from_model"][11].get<double>(), 0.6, 1e-9);

  // --set without a config sets the camera (and the other view settings) alone.
  const fs::path small = folder_ / "small";
  const Result set = Run(std::string("render --dataset ") + EVALRUN_SOURCE_DIR +
                         "/datasets/primitives49.json --object sphere_red --set camera.width=64 "
                         "--set camera.height=48 --set camera.cx=31.5 --set camera.cy=23.5 --out " +
                         small.string());
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(small / "view.json"))["width"], 64);
}

TEST_F(CliTest, ListOptionsDocumentsEveryKey) {
  const Result r = Run("list options");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* key :
       {"camera.width", "lighting.lights[].intensity", "train.azimuth_step_deg", "seed"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
}

TEST_F(CliTest, UnknownSubcommandOptionIsExitTwo) {
  EXPECT_EQ(Run("render --no-such-flag").exit_code, 2);
}

}  // namespace
}  // namespace evalrun
