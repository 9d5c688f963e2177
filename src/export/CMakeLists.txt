# Exports of one level to files users open: PLY, OBJ, GeoPackage, glb, LandXML, GeoTIFF,
# GeoJSON, network graphs, from one model or several tiles merged (tile files read
# through the store), optionally cut to an AOI and reprojected, and the 3D Tiles tileset
# of all levels. GDAL (and io's CRS transforms), GeographicLib (through geo) and
# tinygltf only here (PRIVATE).
tnm_module(export
  SOURCES level_surface.cpp output_file.cpp output_dir.cpp network_selection.cpp network_lines.cpp
          export_tiles.cpp merge_level.cpp check_watertight.cpp export_ply.cpp export_obj.cpp
          export_gpkg.cpp gltf_frame.cpp write_glb.cpp export_glb.cpp export_tiles3d.cpp
          aoi.cpp clip_level.cpp level_extract.cpp reproject.cpp export_landxml.cpp export_geotiff.cpp
          export_geojson.cpp network_graph.cpp store_tiles.cpp store_export.cpp
  PUBLIC_DEPS tnm_model
  PRIVATE_DEPS tnm_store tnm_io tnm_geo GDAL::GDAL TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json TBB::tbb)
