evalrun_library(match
  SOURCES brute_force.cc database.cc distance.cc kdtree.cc matcher.cc
  DEPS evalrun_config evalrun_util)
# Distances must have the same bits in every build: no fused multiply-adds, whatever -march.
# No errno from sqrt (never read), so that Hellinger's square roots vectorise.
target_compile_options(evalrun_match PRIVATE -ffp-contract=off -fno-math-errno)
