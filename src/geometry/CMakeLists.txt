evalrun_library(
    geometry SOURCES pose.cc symmetry.cc view_sampling.cc DEPS evalrun_util Eigen3::Eigen)
