evalrun_library(pose SOURCES distance_field.cc estimate.cc multi_start.cc pose_model.cc refine.cc render_compare.cc render_refine.cc scaling_series.cc verify.cc yaw_vote.cc DEPS evalrun_preprocess
                    evalrun_dataset evalrun_geometry evalrun_config evalrun_util
                        Eigen3::Eigen fmt::fmt)
