evalrun_test(integration_test SOURCES colour_blind_test.cc DEPS evalrun_report evalrun_runner)
evalrun_test(ci_gate_test SOURCES ci_gate_test.cc)
add_dependencies(ci_gate_test evalrun)
