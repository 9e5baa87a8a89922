evalrun_library(match
  SOURCES brute_force.cc classifier.cc database.cc kdtree.cc lsm.cc matcher.cc svm.cc
  DEPS evalrun_histogram evalrun_config evalrun_util)
# The searches sum distances with histogram/kernels.h: the same bits in every build: no fused multiply-adds, whatever -march.
# No errno from sqrt (never read), so that Hellinger's square roots vectorise.
target_compile_options(evalrun_match PRIVATE -ffp-contract=off -fno-math-errno)
# The SVM trains with OpenCV's ml module; OpenCV and Eigen stay inside lsm.cc and svm.cc.
find_package(OpenCV REQUIRED COMPONENTS core ml)
target_link_libraries(evalrun_match PRIVATE opencv_core opencv_ml Eigen3::Eigen)
target_include_directories(evalrun_match SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
