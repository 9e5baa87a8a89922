evalrun_benchmark(render_bench
  SOURCES render_bench.cc
  DEPS evalrun_render evalrun_preprocess evalrun_render_test_objects evalrun_geometry
       evalrun_util)
evalrun_benchmark(cch_bench SOURCES cch_bench.cc DEPS evalrun_descriptors evalrun_pose evalrun_util)
