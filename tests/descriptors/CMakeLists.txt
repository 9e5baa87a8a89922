# Rendered primitive observations shared by the descriptor tests and benchmark.
add_library(evalrun_descriptors_test_clouds STATIC test_clouds.cc)
target_include_directories(evalrun_descriptors_test_clouds PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(evalrun_descriptors_test_clouds PRIVATE ${EVALRUN_WARNINGS})
target_compile_definitions(evalrun_descriptors_test_clouds PRIVATE
                           EVALRUN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(evalrun_descriptors_test_clouds
  PUBLIC evalrun_descriptors evalrun_dataset evalrun_geometry
  PRIVATE evalrun_render evalrun_preprocess evalrun_util)

evalrun_test(descriptors_test
  SOURCES contract_test.cc esf_test.cc grsd_test.cc ourcvfh_test.cc registry_test.cc
  DEPS evalrun_descriptors evalrun_descriptors_test_clouds evalrun_config evalrun_util
       Threads::Threads pcl_features pcl_common)
# esf_test.cc compares with PCL's ESFEstimation.
target_include_directories(descriptors_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

evalrun_benchmark(descriptors_bench
  SOURCES ../bench/descriptors_bench.cc
  DEPS evalrun_descriptors evalrun_descriptors_test_clouds evalrun_util pcl_features pcl_search
       pcl_kdtree pcl_common)
# The benchmark times PCL's ESFEstimation and GRSDEstimation for reference.
target_include_directories(descriptors_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# VOSCH family; the test compares GRSD2 with PCL's GRSDEstimation, the benchmark times LSM/SVM.
evalrun_test(vosch_test SOURCES vosch_test.cc
  DEPS evalrun_descriptors evalrun_descriptors_test_clouds evalrun_config evalrun_util
       pcl_features pcl_search pcl_kdtree pcl_common)
target_include_directories(vosch_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
evalrun_benchmark(vosch_bench SOURCES vosch_bench.cc
  DEPS evalrun_descriptors evalrun_descriptors_test_clouds evalrun_match evalrun_util)

evalrun_test(vcsh_test SOURCES vcsh_test.cc
  DEPS evalrun_descriptors evalrun_descriptors_test_clouds evalrun_config evalrun_util)
evalrun_benchmark(vcsh_bench SOURCES vcsh_bench.cc
  DEPS evalrun_descriptors evalrun_descriptors_test_clouds evalrun_util)

# CCH, the X-Y histogram baseline and the window search (synthetic images only).
evalrun_test(cch_test SOURCES cch_test.cc DEPS evalrun_descriptors evalrun_config evalrun_util)
