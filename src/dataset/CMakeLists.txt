evalrun_library(dataset
  SOURCES catalog.cc manifest.cc mesh.cc model_files.cc obj_loader.cc pcd_loader.cc ply_loader.cc
          point_normals.cc primitives.cc surface_sampling.cc texture.cc organized_scan.cc
          depth_png_loader.cc image_size.cc
  DEPS evalrun_config evalrun_geometry evalrun_util Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)
# PCL (pcd_loader.cc) and OpenCV (texture.cc) stay private: no header of ours includes them.
target_link_libraries(evalrun_dataset PRIVATE pcl_common pcl_io opencv_core opencv_imgproc
                                              opencv_imgcodecs)
