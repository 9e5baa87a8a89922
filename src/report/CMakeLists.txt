evalrun_library(report
  SOURCES catalog_report.cc check.cc compare.cc manifest.cc plots.cc run_report.cc summary_tables.cc table.cc
  DEPS evalrun_runner evalrun_metrics evalrun_config evalrun_util nlohmann_json::nlohmann_json fmt::fmt)
