tnm_unit_test(geo SOURCES utm_test.cpp ecef_test.cpp DEPS tnm_geo)
