# The data model (DESIGN.md section 2). CGAL is used only for exact orientation in
# predicates.cpp, kept in that one translation unit.
tnm_module(model
  SOURCES point_store.cpp mesh.cpp curve_network.cpp tn_model.cpp checks.cpp predicates.cpp
  PUBLIC_DEPS tnm_core
  PRIVATE_DEPS CGAL::CGAL)
