#pragma once
// The constrained Delaunay triangulation of the kept terrain samples and every network
// part (DESIGN.md section 3, step 2), returned as flat arrays in the pre-id space of
// work_points.hpp. CGAL stays inside cdt_build.cpp.
#include <array>
#include <cstdint>
#include <vector>

#include "construct/network_parts.hpp"
#include "construct/work_points.hpp"
#include "io/terrain_samples.hpp"

namespace tnm {

struct ChainEntry {
  std::uint32_t vertex = 0;  // pre id
  std::uint32_t input = 0;   // the NetworkParts vertex this is, or kNone for a vertex the
                             // part passes through (Steiner point or another feature's vertex)
};

struct CdtResult {
  std::vector<std::array<std::uint32_t, 3>> triangles;  // finite faces, counter-clockwise, pre ids
  // Per NetworkParts part: its vertices along the constraint, intersections included;
  // a closed part repeats its first vertex at the end.
  std::vector<std::vector<ChainEntry>> chains;
  std::vector<std::uint32_t> network_vertex;  // pre id each NetworkParts vertex landed on
  std::vector<Vec2> steiner;                  // Steiner vertex first_steiner + i
  std::uint64_t duplicates = 0;               // kept terrain samples that were exact duplicates
  std::uint64_t intersections = 0;            // constraint intersections computed
  std::uint64_t intersections_snapped = 0;    // of those, moved onto an existing vertex
  double snap_max = 0;                        // the farthest one was moved (m), from snap_at
  Vec2 snap_at;
  bool raster_route = false;                  // made by the raster route (plain grid cells direct)
};

// Triangulates terrain samples with flags != 0 (inserted in spatial order; of exact
// duplicates a fixed point (kFixedPointFlags) stays, else the lowest index, and the
// others get flags = 0, their fixed bits OR'ed into the kept one) and the network parts
// as polyline constraints (CGAL Constrained_triangulation_plus_2, exact predicates).
// A constraint intersection is the exact intersection of the two input segments,
// rounded once to the nearest double; when that point does not fit the two triangles
// at the crossed edge (near-collinear overlaps), the exact intersection of the two
// sub-edges is used, and failing that the nearer end of the crossed edge.
// points.xyz/flags grow by the Steiner vertices (flags set to kPointNetwork).
//
// With a raster (grid_cols > 0) the plain grid cells, away from every network and
// with all four posts kept, are split along their Delaunay diagonal directly and only
// the rest goes through CGAL, with the plain cells' borders as constraints; the result
// is checked and the full route runs if the check fails (see cdt_build.cpp). Samples
// that are no post (a tile's border points appended after its posts) go to CGAL and
// make every cell they touch complex; cells with a kNone post are complex too.
// Throws InputError when the points do not span a triangle.
CdtResult build_cdt(WorkPoints& points, const NetworkParts& net, const TerrainSamples* raster = nullptr);

}  // namespace tnm
