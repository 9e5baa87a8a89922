evalrun_library(report
  SOURCES catalog_report.cc manifest.cc table.cc
  DEPS evalrun_runner evalrun_config evalrun_util nlohmann_json::nlohmann_json fmt::fmt)
