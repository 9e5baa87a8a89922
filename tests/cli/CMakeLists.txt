evalrun_test(cli_test E2E SOURCES cli_test.cc DEPS nlohmann_json::nlohmann_json)
add_dependencies(cli_test evalrun)
# OpenCV only to look at the HTML report's screenshot.
evalrun_test(run_cli_test E2E SOURCES run_cli_test.cc
             DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
add_dependencies(run_cli_test evalrun)
