# Domain decomposition (no CGAL, no GDAL). Header-only for now: tile keys.
add_library(tnm_partition INTERFACE)
target_include_directories(tnm_partition INTERFACE ${PROJECT_SOURCE_DIR})
