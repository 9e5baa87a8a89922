evalrun_test(stats_test SOURCES intervals_test.cc significance_test.cc sample_size_test.cc
             DEPS evalrun_stats)
