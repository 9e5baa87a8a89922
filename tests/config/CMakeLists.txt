evalrun_test(config_test SOURCES config_test.cc DEPS evalrun_config)
