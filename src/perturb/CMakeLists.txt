evalrun_library(perturb
  SOURCES background.cc blur.cc clutter.cc colour_adjust.cc depth_noise.cc distance.cc fast_random.cc illumination.cc
          kinect_noise.cc lighting.cc occlusion.cc perturbation.cc registry.cc resolution.cc
          rgb_noise.cc view_utils.cc
  DEPS evalrun_render evalrun_config evalrun_geometry evalrun_util Eigen3::Eigen
       nlohmann_json::nlohmann_json)
# The per-pixel loops select between values with comparisons; GCC turns those into vector code
# only when it may assume floating-point operations do not trap (nothing here uses FP traps, and
# results are unchanged).
target_compile_options(evalrun_perturb PRIVATE -fno-trapping-math)
