evalrun_library(stats
  SOURCES intervals.cc significance.cc sample_size.cc
  DEPS evalrun_metrics evalrun_util)
