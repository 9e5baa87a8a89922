evalrun_test(backproject_test
  SOURCES backproject_test.cc
  DEPS evalrun_preprocess evalrun_render evalrun_render_test_objects pcl_io pcl_common)
target_include_directories(backproject_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

evalrun_test(view_io_test
  SOURCES view_io_test.cc
  DEPS evalrun_preprocess evalrun_render evalrun_render_test_objects evalrun_util pcl_io
       pcl_common opencv_imgcodecs nlohmann_json::nlohmann_json)
target_include_directories(view_io_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# Rendered table scenes and measuring helpers for the preprocess tests and benchmark.
add_library(evalrun_preprocess_test_scenes STATIC test_scenes.cc)
target_include_directories(evalrun_preprocess_test_scenes PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(evalrun_preprocess_test_scenes PRIVATE ${EVALRUN_WARNINGS})
target_link_libraries(evalrun_preprocess_test_scenes PUBLIC evalrun_preprocess evalrun_render
                      evalrun_dataset evalrun_geometry)

evalrun_test(preprocess_test
  SOURCES colour_segmentation_test.cc filters_test.cc mls_test.cc normals_test.cc pipeline_test.cc
          segmentation_test.cc
  DEPS evalrun_preprocess evalrun_preprocess_test_scenes evalrun_render_test_objects
       evalrun_config evalrun_util Threads::Threads)

evalrun_benchmark(preprocess_bench
  SOURCES ../bench/preprocess_bench.cc
  DEPS evalrun_preprocess evalrun_preprocess_test_scenes evalrun_render_test_objects
       evalrun_util)
