evalrun_library(metrics
  SOURCES aggregate.cc model_distance.cc pose_error.cc recognition.cc score.cc
  DEPS evalrun_geometry evalrun_config evalrun_util Eigen3::Eigen)
