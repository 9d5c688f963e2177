#pragma once
// Merging one level of several tiles into one LevelSurface, welding the vertices the
// tiles share. Tiles share exactly their border vertices, and those have bit-identical
// coordinates by construction (grid lines from one function, border vertices from one
// border file), so the weld compares bit patterns: x, y AND z must be exactly equal.
// There is deliberately no distance tolerance: a tolerance would hide a crack (two
// tiles that disagree on a border vertex) instead of exposing it to check_watertight.
// Consequence: -0.0 and +0.0 are different coordinates here.
#include <string>
#include <vector>

#include "export/export_tiles.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"

namespace tnm {

// Streaming merge: add() one tile at a time; only the merged surface is kept.
//
// Output order: tile by tile in add() order, each tile's used vertices in PointStore
// order (as level_surface), a vertex bit-identical to one already merged taking that
// one's index; triangles tile by tile in mesh order. So one tile alone gives exactly
// level_surface(tile, level) (unless the tile itself repeats a coordinate).
class SurfaceWelder {
 public:
  explicit SurfaceWelder(std::size_t level);

  // Throws ConfigError naming the tile if it has no level `level`, RuntimeError if its
  // CRS differs from the first tile's, its mesh uses a vertex it does not have, or the
  // merged surface would exceed 2^32 - 2 vertices.
  void add(const TNModel& tile, const std::string& name);
  // A surface piece (e.g. a tile's level clipped to an AOI, export/clip_level.hpp): its
  // vertices welded in order, its triangles appended. The caller checks the CRS.
  void add(const LevelSurface& piece);

  std::size_t tiles() const { return tiles_; }
  std::size_t welded() const { return welded_; }  // tile vertices that reused a merged one
  const LevelSurface& surface() const { return s_; }
  LevelSurface take() { return std::move(s_); }

 private:
  std::uint32_t find_or_add(const Vec3& v);
  void grow();

  LevelSurface s_;
  std::vector<std::uint32_t> slots_;    // open addressing over s_.vertices (kNone = empty)
  std::vector<std::uint32_t> scratch_;  // per tile: its vertex -> merged index
  std::size_t tiles_ = 0, welded_ = 0;
  std::string first_name_, crs_wkt_;
};

// All tiles in memory.
LevelSurface merge_level(const std::vector<const TNModel*>& tiles, std::size_t level);
// Tiles visited one at a time (one tile plus the merged output in memory).
LevelSurface merge_level(const ExportTiles& tiles, std::size_t level);
// For the mesh exporters: merge_level(tiles, opt.level), also checking that every tile
// has the networks opt.networks names (ConfigError otherwise, as select_networks).
LevelSurface merge_level(const ExportTiles& tiles, const ExportOptions& opt);

}  // namespace tnm
