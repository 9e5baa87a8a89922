evalrun_test(integration_test E2E SOURCES colour_blind_test.cc DEPS evalrun_report evalrun_runner)
evalrun_test(ci_gate_test E2E SOURCES ci_gate_test.cc)
add_dependencies(ci_gate_test evalrun)
