evalrun_library(preprocess
  SOURCES backproject.cc view_io.cc
  DEPS evalrun_render evalrun_util Eigen3::Eigen fmt::fmt)
# PRIVATE: OpenCV and JSON are used in view_io.cc only.
target_link_libraries(evalrun_preprocess PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                                                 nlohmann_json::nlohmann_json)
