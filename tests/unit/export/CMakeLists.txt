# GDAL is linked here only to read the exported GeoPackages back (and the real DEM).
tnm_unit_test(export
  SOURCES level_surface_test.cpp export_ply_test.cpp export_obj_test.cpp export_gpkg_test.cpp
  DEPS tnm_export GDAL::GDAL)
