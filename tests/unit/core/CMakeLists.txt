tnm_unit_test(core SOURCES checksum_test.cpp DEPS tnm_core)
