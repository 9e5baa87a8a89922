evalrun_library(perturb
  SOURCES background.cc blur.cc clutter.cc colour_adjust.cc corruption.cc flying_pixels.cc holes.cc depth_noise.cc distance.cc fast_random.cc illumination.cc
          jpeg.cc kinect_noise.cc lighting.cc motion_blur.cc occlusion.cc outliers.cc perturbation.cc registry.cc resolution.cc
          rgb_noise.cc view_utils.cc
  DEPS evalrun_render evalrun_config evalrun_geometry evalrun_util Eigen3::Eigen
       nlohmann_json::nlohmann_json)
# The per-pixel loops select between values with comparisons; GCC turns those into vector code
# only when it may assume floating-point operations do not trap (nothing here uses FP traps, and
# results are unchanged).
target_compile_options(evalrun_perturb PRIVATE -fno-trapping-math)
# PRIVATE: OpenCV's codec for the jpeg perturbation (jpeg.cc); no header of ours includes it.
target_link_libraries(evalrun_perturb PRIVATE opencv_core opencv_imgcodecs opencv_imgproc)
