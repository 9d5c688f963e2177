tnm_unit_test(model SOURCES mesh_test.cpp checks_test.cpp point_store_test.cpp DEPS tnm_model)
