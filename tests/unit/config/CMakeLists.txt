tnm_unit_test(config SOURCES load_config_test.cpp config_to_yaml_test.cpp DEPS tnm_config)
