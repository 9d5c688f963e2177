# GDAL is linked here only to read the exported files back (and the real DEM);
# tnm_store to write tile files for the multi-tile exports.
tnm_unit_test(export
  SOURCES level_surface_test.cpp merge_level_test.cpp check_watertight_test.cpp export_ply_test.cpp
          export_obj_test.cpp export_gpkg_test.cpp clip_level_test.cpp
  DEPS tnm_export tnm_store GDAL::GDAL)
