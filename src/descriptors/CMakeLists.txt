evalrun_library(descriptors
  SOURCES c3hlac.cc cch.cc cch_search.cc cvfh.cc descriptor_common.cc esf.cc grsd.cc grsd2.cc
          ourcvfh.cc pcl_conversion.cc registry.cc voxel_grid.cc vosch.cc
          vcsh.cc vfh.cc xy_histogram.cc
  DEPS evalrun_histogram evalrun_preprocess evalrun_config evalrun_geometry evalrun_util Eigen3::Eigen
       nlohmann_json::nlohmann_json)
# PRIVATE: PCL stays inside this library's .cc files.
target_link_libraries(evalrun_descriptors PRIVATE pcl_features pcl_filters pcl_search pcl_kdtree
                                                  pcl_common)
target_include_directories(evalrun_descriptors SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
