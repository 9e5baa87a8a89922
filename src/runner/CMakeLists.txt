evalrun_library(runner
  SOURCES catalog_run.cc descriptor_pipeline.cc experiment.cc image_search_pipeline.cc
          image_trials.cc journal.cc pipeline_registry.cc progress.cc results.cc run.cc
          scaling_series_pipeline.cc scene_composer.cc scene_select.cc scene_source.cc scoring.cc
          surface.cc test_source.cc training.cc training_store.cc
  DEPS evalrun_pose evalrun_metrics evalrun_match evalrun_descriptors evalrun_preprocess
       evalrun_perturb evalrun_render evalrun_dataset evalrun_config evalrun_geometry evalrun_util)
