evalrun_test(metrics_test
  SOURCES aggregate_test.cc model_distance_test.cc pose_error_test.cc
          recognition_test.cc score_test.cc
  DEPS evalrun_metrics)
evalrun_benchmark(metrics_bench SOURCES ../bench/metrics_bench.cc DEPS evalrun_metrics)
