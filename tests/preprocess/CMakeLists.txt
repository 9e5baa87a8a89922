evalrun_test(backproject_test
  SOURCES backproject_test.cc
  DEPS evalrun_preprocess evalrun_render evalrun_render_test_objects pcl_io pcl_common)
target_include_directories(backproject_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

evalrun_test(view_io_test
  SOURCES view_io_test.cc
  DEPS evalrun_preprocess evalrun_render evalrun_render_test_objects evalrun_util pcl_io
       pcl_common opencv_imgcodecs nlohmann_json::nlohmann_json)
target_include_directories(view_io_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
