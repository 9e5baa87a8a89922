evalrun_library(preprocess
  SOURCES backproject.cc filters.cc mls.cc neighbour_grid.cc normals.cc pipeline.cc
          colour_segmentation.cc segmentation.cc table_scene.cc view_io.cc
  DEPS evalrun_render evalrun_dataset evalrun_geometry evalrun_config evalrun_util Eigen3::Eigen
       fmt::fmt)
# PRIVATE: OpenCV and JSON are used in view_io.cc only, PCL (its MLS) in mls.cc only: no header
# of ours includes them.
target_link_libraries(evalrun_preprocess PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                                                 nlohmann_json::nlohmann_json pcl_surface
                                                 pcl_search pcl_kdtree pcl_common)
target_include_directories(evalrun_preprocess SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
