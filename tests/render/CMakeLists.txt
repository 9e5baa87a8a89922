# Meshes built in code, and the YCB banana, for the render, preprocess and bench tests.
add_library(evalrun_render_test_objects STATIC test_objects.cc)
target_include_directories(evalrun_render_test_objects PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_compile_options(evalrun_render_test_objects PRIVATE ${EVALRUN_WARNINGS})
target_compile_definitions(evalrun_render_test_objects PRIVATE
                           EVALRUN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(evalrun_render_test_objects PUBLIC evalrun_dataset evalrun_geometry
                      Eigen3::Eigen)

evalrun_test(osmesa_renderer_test
  SOURCES osmesa_renderer_test.cc
  DEPS evalrun_render evalrun_preprocess evalrun_render_test_objects evalrun_geometry
       evalrun_util Threads::Threads)

evalrun_test(vertex_order_test
  SOURCES vertex_order_test.cc
  DEPS evalrun_render)

evalrun_test(scene_render_test
  SOURCES scene_render_test.cc
  DEPS evalrun_render evalrun_render_test_objects evalrun_dataset evalrun_geometry evalrun_util)
