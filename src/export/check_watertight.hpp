#pragma once
// check_watertight: edge-use counts of a (merged) level surface. A level merged from
// watertight tiles uses every interior edge exactly twice, in opposite directions, so
// its boundary edges all lie on the domain's outer boundary; a crack between two tiles
// shows as boundary edges on the shared border line.
#include <cstddef>
#include <utility>
#include <vector>

#include "core/geometry.hpp"
#include "export/level_surface.hpp"

namespace tnm {

struct WatertightReport {
  std::size_t non_manifold_edges = 0;  // undirected edges used by more than two triangles
  std::size_t boundary_edges = 0;      // undirected edges used by exactly one triangle
  // The boundary edges as (from, to) in their triangle's CCW direction (so the outer
  // boundary of the domain runs counter-clockwise), ordered by their vertex indices:
  // a caller tests that they lie on the domain's outer boundary only.
  std::vector<std::pair<Vec2, Vec2>> boundary_segments;
  std::size_t misoriented_edges = 0;     // used by two triangles in the same direction
  std::size_t degenerate_triangles = 0;  // with a repeated vertex index (their edges are skipped)
};

// O(T log d) time for T triangles of largest vertex degree d; about 12 bytes per
// triangle of scratch memory. Throws RuntimeError for a vertex index out of range of
// surface.vertices, more than 2^31 - 1 vertices or more than (2^32 - 2) / 3 triangles.
WatertightReport check_watertight(const LevelSurface& surface);

}  // namespace tnm
