evalrun_test(cli_test SOURCES cli_test.cc DEPS nlohmann_json::nlohmann_json)
add_dependencies(cli_test evalrun)
evalrun_test(run_cli_test SOURCES run_cli_test.cc DEPS nlohmann_json::nlohmann_json)
add_dependencies(run_cli_test evalrun)
