tnm_unit_test(config SOURCES load_config_test.cpp DEPS tnm_config)
