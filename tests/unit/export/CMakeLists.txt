# GDAL is linked here only to read the exported files back (and the real DEM);
# tnm_store to write tile files for the multi-tile exports; tinygltf to read the glb
# files back, GeographicLib and tnm_io for independent ECEF references and CRS; TBB to
# hand the tiles over from task arenas of several sizes.
tnm_unit_test(export
  SOURCES level_surface_test.cpp merge_level_test.cpp check_watertight_test.cpp export_ply_test.cpp
          export_obj_test.cpp export_gpkg_test.cpp export_glb_test.cpp export_tiles3d_test.cpp
          clip_level_test.cpp level_extract_test.cpp extract_writers_test.cpp network_graph_test.cpp
          aoi_test.cpp
  DEPS tnm_export tnm_store tnm_io GDAL::GDAL TinyGLTF::TinyGLTF GeographicLib::GeographicLib
       nlohmann_json::nlohmann_json TBB::tbb)
