evalrun_test(runner_test SOURCES run_test.cc surface_test.cc DEPS evalrun_report evalrun_runner)
