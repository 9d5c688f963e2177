# Construct tests build small seeded terrains and hand-made networks; the real-data
# test reads ../shared/data through the io module. GMP/MPFR (via CGAL::CGAL) give an
# independent exact reference for rounded intersection points.
tnm_unit_test(construct
  SOURCES construct_fixtures.cpp lake_index_test.cpp sample_heights_test.cpp cdt_build_test.cpp topology_test.cpp
          lakes_test.cpp river_profile_test.cpp snap_test.cpp build_finest_level_test.cpp
          tile_support_test.cpp fixed_points_test.cpp
  DEPS tnm_construct tnm_io CGAL::CGAL)
