# The io tests write their small inputs with GDAL/OGR into temporary directories,
# hence the direct GDAL link.
tnm_unit_test(io
  SOURCES crs_test.cpp raster_reader_test.cpp point_reader_test.cpp vector_reader_test.cpp
          convex_hull_test.cpp self_intersection_test.cpp domain_clipper_test.cpp
          terrain_window_test.cpp point_index_test.cpp csv_points_test.cpp
          gdal_fixtures.cpp
  DEPS tnm_io GDAL::GDAL fmt::fmt)
