tnm_module(geo
  SOURCES utm.cpp ecef.cpp
  PUBLIC_DEPS tnm_core
  PRIVATE_DEPS GeographicLib::GeographicLib)
