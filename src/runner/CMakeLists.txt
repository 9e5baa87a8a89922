evalrun_library(runner
  SOURCES catalog_run.cc experiment.cc
  DEPS evalrun_preprocess evalrun_perturb evalrun_render evalrun_dataset evalrun_config evalrun_geometry evalrun_util)
