# libFuzzer targets over what users feed in (README.md here); scripts/fuzz builds them in
# build-fuzz/ with clang, ASan and UBSan (EVALRUN_FUZZ=ON) and runs them over their corpora.
foreach(target document mesh image bop)
  add_executable(${target}_fuzz ${target}_fuzz.cc)
  target_compile_options(${target}_fuzz PRIVATE ${EVALRUN_WARNINGS})
  target_include_directories(${target}_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${target}_fuzz PRIVATE evalrun_dataset evalrun_config -fsanitize=fuzzer)
  target_compile_definitions(${target}_fuzz PRIVATE EVALRUN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()
