#pragma once
// Cutting network polylines at tile borders (DESIGN.md section 1). Every crossing of
// a segment with a grid line is computed once, exactly (rational arithmetic, GMP),
// and rounded once to the nearest double, with the coordinate on the grid line set
// to the line itself; both tiles of a border therefore read identical coordinates.
// A segment through a grid corner gives one crossing, at the corner.
#include <span>
#include <vector>

#include "core/geometry.hpp"
#include "partition/tiling_scheme.hpp"

namespace tnm {

struct PolylinePiece {
  TileKey tile;
  std::vector<Vec3> points;   // z interpolated linearly at crossings (NaN stays NaN)
  bool starts_at_border = false;
  bool ends_at_border = false;
  bool closed = false;           // a ring wholly inside one tile (no repeated end point)
  std::size_t first_vertex = 0;  // index in the input of the first input vertex it holds
};

// Splits an open polyline (or a closed ring, when closed) into pieces, one per tile
// run. Pieces keep input order. For a ring that never leaves its tile the single piece
// is the ring itself (closed, no border ends).
std::vector<PolylinePiece> cut_polyline(const TilingScheme& s, std::span<const Vec3> pts, bool closed);

// The exact crossing of segment p-q with the vertical line x = X (requires p.x != q.x
// and X between them), rounded once to the nearest double; x is set to X.
Vec2 cross_vertical(Vec2 p, Vec2 q, double X);
Vec2 cross_horizontal(Vec2 p, Vec2 q, double Y);

}  // namespace tnm
