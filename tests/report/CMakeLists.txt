evalrun_test(
    report_test SOURCES check_test.cc plots_test.cc summary_tables_test.cc DEPS evalrun_report)
