evalrun_library(pose SOURCES estimate.cc pose_model.cc refine.cc verify.cc DEPS evalrun_preprocess
                    evalrun_dataset evalrun_geometry evalrun_config evalrun_util
                        Eigen3::Eigen fmt::fmt)
