evalrun_library(config
  SOURCES document.cc fields.cc
  DEPS evalrun_util nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen fmt::fmt)
