tnm_unit_test(core SOURCES checksum_test.cpp log_test.cpp DEPS tnm_core)
