# A VCSH-sized clustered histogram database shared by the matching tests and benchmark.
add_library(evalrun_match_test_data STATIC synthetic_histograms.cc)
target_include_directories(evalrun_match_test_data PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(evalrun_match_test_data PRIVATE ${EVALRUN_WARNINGS})
target_link_libraries(evalrun_match_test_data PUBLIC evalrun_match evalrun_util)

evalrun_test(match_test
  SOURCES brute_force_test.cc database_test.cc distance_test.cc kdtree_test.cc matcher_test.cc
  DEPS evalrun_match evalrun_match_test_data evalrun_config Threads::Threads)

# classifier_test compares the SVM's ranking with OpenCV's own predict().
evalrun_test(classifier_test SOURCES classifier_test.cc
  DEPS evalrun_match evalrun_config evalrun_util Threads::Threads opencv_core opencv_ml)
target_include_directories(classifier_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# FLANN's own kd-tree is benchmarked as the reference for ours; its headers need LZ4 at link.
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
evalrun_benchmark(match_bench
  SOURCES ../bench/match_bench.cc
  DEPS evalrun_match evalrun_match_test_data PkgConfig::LZ4)
