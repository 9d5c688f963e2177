# Level hierarchy by certified half-edge collapse (DESIGN.md section 4). CGAL is used
# only for the exact incircle fallback in fast_predicates.cpp.
tnm_module(decimate
  SOURCES build_levels.cpp decimator.cpp lattice_start.cpp link_tracker.cpp fast_predicates.cpp
  PUBLIC_DEPS tnm_model
  PRIVATE_DEPS CGAL::CGAL)
