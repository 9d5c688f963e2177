#pragma once
// Conversion of the construction result to the TN-model's finest level (DESIGN.md
// section 3, step 4): final vertex numbering, compact half-edge mesh, link chains.
#include <string>

#include "construct/cdt_build.hpp"
#include "construct/topology.hpp"
#include "construct/work_points.hpp"
#include "model/tn_model.hpp"

namespace tnm {

// Points are the pre ids with flags != 0, in pre-id order (kept terrain samples in
// input order, then network vertices, then intersections in constraint order). The
// mesh holds the triangles counter-clockwise, each rotated to start at its smallest
// vertex id, sorted; twins as Mesh::build_twins sets them (computed in linear time
// here, see to_model.cpp); every link edge flagged
// kEdgeConstrained | edge_flag(class) on both half-edges. One level, tolerance 0.
// Throws RuntimeError if a link edge is missing from the mesh (an internal error).
// points and cdt are consumed (the kept points become the model's, in place). With a
// raster (grid_cols > 0) the model's lattice maps each post to its final vertex.
TNModel to_model(WorkPoints&& points, CdtResult&& cdt, Topology&& topo, const std::string& crs_wkt,
                 ConstructionReport&& report, const TerrainSamples* raster = nullptr);

}  // namespace tnm
