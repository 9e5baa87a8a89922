#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace evalrun::testing {

// 2 descriptors × 3 noise levels, numbers chosen so each column has a known best:
//   recognition  esf 90 / 85 / 50    grsd 80 / 85 (tie) / 60
//   rot median   esf 2.0 / 3.0 / NaN grsd 2.5 / 1.0 / 8.0   (lower is better)
inline nlohmann::json OneAxisSummary() {
  using nlohmann::json;
  auto row = [](const std::string& d, int sigma, double rr, double ps, json rot) {
    return json{{"descriptor", d},
                {"condition", {{"perturb.depth_noise.sigma_mm", sigma}}},
                {"n_trials", 40},
                {"n_failed", 1},
                {"recognition_rate", rr},
                {"pose_success_rate", ps},
                {"top_k_rates", {rr, rr, rr}},
                {"rot_err_deg", {{"mean", 3.1}, {"median", rot}, {"rmse", 4.2}}},
                {"trans_err_mm", {{"mean", 5.0}, {"median", 4.0 + sigma}, {"rmse", 6.0}}},
                {"add_mm", {{"mean", 7.0}, {"median", 6.0}}},
                {"time_ms",
                 {{"feature", {{"mean", 8}, {"median", d == "esf" ? 8 : 3}, {"p95", 9}}},
                  {"match", {{"mean", 1}, {"median", 1}, {"p95", 2}}},
                  {"pose", {{"mean", 2}, {"median", 2}, {"p95", 3}}},
                  {"render", {{"mean", 4}, {"median", 4}, {"p95", 5}}}}},
                {"train", {{"views", 840}, {"seconds", 12.5}}}};
  };
  json rows = json::array();
  rows.push_back(row("esf", 0, 0.9, 0.5, 2.0));
  rows.push_back(row("esf", 2, 0.85, 0.4, 3.0));
  rows.push_back(row("esf", 4, 0.5, 0.2, nullptr));
  rows.push_back(row("grsd", 0, 0.8, 0.45, 2.5));
  rows.push_back(row("grsd", 2, 0.85, 0.3, 1.0));
  rows.push_back(row("grsd", 4, 0.6, 0.1, 8.0));
  return json{{"experiment", "noise_test"},
              {"sweep", {{{"key", "perturb.depth_noise.sigma_mm"}, {"values", {0, 2, 4}}}}},
              {"descriptors", {"esf", "grsd"}},
              {"rows", rows}};
}

// A fresh folder per test, removed afterwards.
class ScratchFolder {
 public:
  ScratchFolder() {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            (std::string("evalrun_report_") + test->test_suite_name() + "_" + test->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() { std::filesystem::remove_all(path_); }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  std::string Path(const std::string& name) const { return (path_ / name).string(); }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace evalrun::testing
