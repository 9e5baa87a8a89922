evalrun_test(pose_test SOURCES pose_test.cc DEPS evalrun_pose)
evalrun_benchmark(pose_bench SOURCES pose_bench.cc DEPS evalrun_pose)
evalrun_test(yaw_vote_test SOURCES yaw_vote_test.cc DEPS evalrun_pose)
