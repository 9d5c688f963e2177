#pragma once
// TilingScheme: the regular grid of axis-aligned tiles over a domain in the working CRS
// (DESIGN.md section 1). Grid lines are computed by one function (line_x, line_y), so
// every tile, border and corner that shares a line gets bit-identical coordinates.
// Tiles are half-open: a point on the line between two tiles belongs to the east (or
// north) one.
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "partition/tile_key.hpp"

namespace tnm {

struct TilingScheme {
  double x0 = 0, y0 = 0;          // south-west corner of tile (0, 0)
  double size_x = 0, size_y = 0;  // tile edge along x and y (working CRS units)
  int cols = 1, rows = 1;

  double line_x(int c) const { return c >= cols ? x_end : x0 + c * size_x; }
  double line_y(int r) const { return r >= rows ? y_end : y0 + r * size_y; }
  double x_end = 0, y_end = 0;    // east and north edge of the domain (last lines)

  Box2 tile_box(const TileKey& k) const {
    return {line_x(k.col), line_y(k.row), line_x(k.col + 1), line_y(k.row + 1)};
  }
  // The tile that owns (x, y) under the half-open rule; clamped to the grid.
  TileKey tile_of(double x, double y) const;
  // All tiles, row-major from the south-west (the canonical order).
  std::vector<TileKey> tiles() const;
  std::size_t num_tiles() const { return static_cast<std::size_t>(cols) * rows; }
};

// Raster posts in the working CRS, when the raster's own CRS is the working CRS and
// its grid is axis-aligned: tile lines are snapped to post columns and rows.
struct PostLattice {
  double x_first = 0, y_first = 0;  // centre of the south-west post
  double dx = 0, dy = 0;            // post spacing (> 0)
  int cols = 0, rows = 0;
};

// Tiles of edge ~tile_size over the domain box (tile_size <= 0: one tile). With a post
// lattice the grid origin is the first post and the tile edges are whole multiples of
// the post spacing, so borders run through posts.
TilingScheme make_tiling(const Box2& domain, double tile_size, const std::optional<PostLattice>& posts);

}  // namespace tnm
