evalrun_test(util_test SOURCES util_test.cc DEPS evalrun_util)
