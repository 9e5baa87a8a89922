evalrun_test(runner_test SOURCES run_test.cc surface_test.cc DEPS evalrun_report evalrun_runner)
evalrun_test(scaling_series_pipeline_test E2E SOURCES scaling_series_pipeline_test.cc
             DEPS evalrun_runner)
evalrun_test(image_trials_test SOURCES image_trials_test.cc DEPS evalrun_runner)
evalrun_test(scene_composer_test SOURCES scene_composer_test.cc DEPS evalrun_runner)
evalrun_test(scene_source_test E2E SOURCES scene_source_test.cc DEPS evalrun_report evalrun_runner)
evalrun_test(render_refine_run_test E2E SOURCES render_refine_run_test.cc DEPS evalrun_runner)
evalrun_test(journal_test SOURCES journal_test.cc DEPS evalrun_runner)
evalrun_test(pipeline_test SOURCES pipeline_test.cc DEPS evalrun_runner)
