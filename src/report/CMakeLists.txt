evalrun_library(report
  SOURCES catalog_report.cc check.cc compare.cc gallery.cc html_report.cc manifest.cc outcomes.cc plan_report.cc thumbnails.cc plots.cc robustness.cc run_report.cc summary_tables.cc table.cc bop.cc bop_export.cc pose_overlay.cc scene_pictures.cc show_trial.cc
  DEPS evalrun_runner evalrun_stats evalrun_metrics evalrun_config evalrun_util nlohmann_json::nlohmann_json fmt::fmt)
# PRIVATE: OpenCV draws and encodes the pose overlays (pose_overlay.cc); no header of ours
# includes it.
target_link_libraries(evalrun_report PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
