evalrun_test(runner_test SOURCES run_test.cc surface_test.cc DEPS evalrun_report evalrun_runner)
evalrun_test(scaling_series_pipeline_test SOURCES scaling_series_pipeline_test.cc
             DEPS evalrun_runner)
evalrun_test(image_trials_test SOURCES image_trials_test.cc DEPS evalrun_runner)
evalrun_test(scene_composer_test SOURCES scene_composer_test.cc DEPS evalrun_runner)
evalrun_test(scene_source_test SOURCES scene_source_test.cc DEPS evalrun_report evalrun_runner)
evalrun_test(render_refine_run_test SOURCES render_refine_run_test.cc DEPS evalrun_runner)
