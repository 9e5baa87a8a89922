configure_file(evalrun_build_config.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/evalrun_build_config.h)
evalrun_library(util
  SOURCES build_info.cc error.cc files.cc hash.cc log.cc parallel.cc process.cc random.cc
  DEPS fmt::fmt Threads::Threads)
target_include_directories(evalrun_util PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
