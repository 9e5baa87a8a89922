add_executable(evalrun main.cc)
target_compile_options(evalrun PRIVATE ${EVALRUN_WARNINGS})
target_link_libraries(evalrun PRIVATE evalrun_report evalrun_runner CLI11::CLI11)
set_target_properties(evalrun PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
