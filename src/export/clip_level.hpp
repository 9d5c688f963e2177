#pragma once
// Clipping a level's surface and its link chains to an area of interest (Aoi) so that
// the result stays watertight, within one tile and across tiles.
//
// Every triangle is clipped against each convex piece of the AOI it meets (Sutherland-
// Hodgman, one half-plane per piece edge, sides decided by the exact orient2d) and the
// convex result is ear-triangulated. A point the clip creates is a pure function of
// what defines it, never of the triangle being clipped:
// - a mesh edge crossing a piece's edge line: computed from the edge's endpoints and the
//   line's endpoints, each pair taken in lexicographic (x, y, z) order; x (y) is the
//   line's own value when the line is vertical (horizontal), so the points of a box AOI
//   lie exactly on it; z is linear along the edge. An endpoint lying exactly on the line
//   is returned as is; a line's corner lying exactly on the edge is returned with z
//   linear along the edge.
// - an AOI corner inside a triangle: its own x, y; z on the triangle's plane (linear
//   along the edge if it lies exactly on one, the vertex's z if it is one).
// So the two triangles of a mesh edge (in one tile or in two tiles) make bit-identical
// points on it, and welding the clipped pieces by exact coordinates closes the mesh.
// A non-convex AOI adds edges along its pieces' diagonals inside the AOI; they lie on
// the level's surface (heights are interpolated, never changed).
//
// The AOI is inclusive: a triangle touching it only along an edge or at a point
// contributes no area and is dropped; a vertex on the AOI's outline is kept.
#include <span>
#include <vector>

#include "export/aoi.hpp"
#include "export/level_surface.hpp"

namespace tnm {

// Exact: the triangles' parts inside the AOI. whole_triangles: every triangle whose
// intersection with the AOI has positive area, unclipped.
enum class ClipMode { exact, whole_triangles };

struct ClippedSurface {
  // Vertices: the input's vertices that a kept triangle uses, in input order, then the
  // points the clip created, in order of creation (each once). Triangles CCW, in input
  // triangle order (the pieces of one input triangle consecutive).
  LevelSurface surface;
  // Per input triangle: 0 dropped, 1 kept whole, 2 clipped into pieces.
  std::vector<std::uint8_t> fate;
};

ClippedSurface clip_surface(const LevelSurface& s, const Aoi& aoi, ClipMode mode);

// One piece of a polyline clipped to the AOI (exact mode).
struct ClippedPolyline {
  std::vector<Vec3> points;  // at least 2, consecutive points distinct
  bool from_start = false;   // begins at the input's first point
  bool to_end = false;       // ends at the input's last point
};

// The parts of a polyline (a link chain: consecutive points are mesh edges of the
// level) inside the AOI, in order along it. A cut point is the same point
// clip_surface makes on that mesh edge, so a clipped link stays on the clipped mesh's
// edges; the points where an edge crosses a diagonal between two pieces are kept too.
// Parts of zero length (a touch) are dropped.
std::vector<ClippedPolyline> clip_polyline(std::span<const Vec3> points, const Aoi& aoi);

// The point where mesh edge ab crosses the line through p and q (the canonical clip
// point described above). Requires a and b on strictly different sides of the line, or
// one of them on it.
Vec3 edge_line_crossing(Vec3 a, Vec3 b, Vec2 p, Vec2 q);

}  // namespace tnm
