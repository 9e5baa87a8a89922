# Rendered primitives and measuring helpers shared by the perturbation tests and benchmark.
add_library(evalrun_perturb_test_views STATIC test_views.cc)
target_include_directories(evalrun_perturb_test_views PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(evalrun_perturb_test_views PRIVATE ${EVALRUN_WARNINGS})
target_compile_definitions(evalrun_perturb_test_views PRIVATE
                           EVALRUN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(evalrun_perturb_test_views PUBLIC evalrun_dataset evalrun_render
                      evalrun_geometry)

evalrun_test(perturb_test
  SOURCES clutter_test.cc corruption_test.cc sensor_artifacts_test.cc depth_noise_test.cc illumination_test.cc occlusion_test.cc
          perturbation_test.cc
  DEPS evalrun_perturb evalrun_perturb_test_views Threads::Threads)
evalrun_benchmark(perturb_bench
  SOURCES ../bench/perturb_bench.cc
  DEPS evalrun_perturb evalrun_perturb_test_views)
