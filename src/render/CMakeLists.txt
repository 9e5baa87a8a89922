evalrun_library(render
  SOURCES renderer.cc osmesa_renderer.cc vertex_order.cc
  DEPS evalrun_config evalrun_geometry evalrun_util Eigen3::Eigen fmt::fmt)
# PRIVATE: GL stays out of the headers, so users of render need no OSMesa include paths.
target_link_libraries(evalrun_render PRIVATE PkgConfig::OSMESA)
