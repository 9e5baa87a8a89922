evalrun_library(
    geometry SOURCES point_index.cc pose.cc symmetry.cc view_sampling.cc DEPS evalrun_util Eigen3::Eigen)
