evalrun_test(
    report_test SOURCES check_test.cc html_report_test.cc plots_test.cc robustness_test.cc
    statistics_report_test.cc
    summary_tables_test.cc
    DEPS evalrun_report)
# OpenCV here only to decode the overlay PNGs the test writes.
evalrun_test(report_bop_test SOURCES bop_test.cc pose_overlay_test.cc
             DEPS evalrun_report opencv_core opencv_imgcodecs)
