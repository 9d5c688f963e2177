# Construction of the finest level T_N (DESIGN.md section 3). CGAL is confined to the
# two triangulation translation units (sample_heights.cpp, cdt_build.cpp); every other
# step works on flat arrays and compiles without it.
tnm_module(construct
  SOURCES
    build_finest_level.cpp
    network_parts.cpp
    sample_heights.cpp
    network_heights.cpp
    lake_index.cpp
    point_grid.cpp
    snap.cpp
    lakes.cpp
    cdt_build.cpp
    topology.cpp
    river_profile.cpp
    to_model.cpp
    tile_support.cpp
    line_vertices.cpp
  PUBLIC_DEPS tnm_model
  PRIVATE_DEPS CGAL::CGAL)
