# Domain decomposition: tiling scheme, borders and corners, polyline cuts at borders,
# 1D border profile decimation, shards. No CGAL, no GDAL; GMP for exact crossings.
find_library(GMP_LIBRARY gmp REQUIRED)
add_library(tnm_partition STATIC tiling_scheme.cpp border_profile.cpp cut_polyline.cpp shard.cpp)
target_include_directories(tnm_partition PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tnm_partition PUBLIC tnm_core PRIVATE ${GMP_LIBRARY} tnm_compile_options)
