# Histogram distances and kernels: below descriptors (their default distances) and match (the
# searches that use the same kernels).
evalrun_library(histogram SOURCES distance.cc DEPS evalrun_util)
# Distances must have the same bits in every build: no fused multiply-adds, whatever -march.
# No errno from sqrt (never read), so that Hellinger's square roots vectorise.
target_compile_options(evalrun_histogram PRIVATE -ffp-contract=off -fno-math-errno)
