#pragma once
// Terrain samples of a tile in the working CRS, as read by io/ (raster posts or
// scattered points), plus the domain outline that networks are clipped to.
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"
#include "core/ids.hpp"

namespace tnm {

// A bad sample that a window read skipped (on_bad_sample: skip), at its working-CRS
// position, so that the job can list it once (in the tile that owns the position).
struct SkippedSample {
  enum class Fault : std::uint8_t {
    invalid_height,      // NaN, infinite, or a null z_field
    duplicate_conflict,  // same x,y as an earlier point but another height (the first is kept)
  };
  Vec2 at;
  Fault fault = Fault::invalid_height;
};

struct TerrainSamples {
  std::vector<Vec3> points;  // working CRS; nodata / invalid samples excluded

  // Raster input only (grid_cols > 0): the post grid in raster order (row 0 = first
  // raster row), post_index[r * grid_cols + c] = index into points or kNone (nodata).
  // A window read (read_terrain_window) describes the sub-grid it read: its post
  // (c, r) is raster post (grid_col0 + c, grid_row0 + r).
  int grid_col0 = 0;
  int grid_row0 = 0;
  int grid_cols = 0;
  int grid_rows = 0;
  std::vector<std::uint32_t> post_index;

  // Per point PointFlag bits; empty = all kPointTerrain. kPointBorder / kPointCorner /
  // kPointLocked points are fixed: never dropped by snap, lakes (drop_interior) or
  // duplicates, flags kept in the output. (Tiled jobs append a tile's border points
  // after its own samples; they are in no post_index.)
  std::vector<std::uint8_t> point_flags;

  // Counterclockwise outline of the area the samples cover, in the working CRS (for a
  // raster: the rectangle through the outer post centres, densified and reprojected;
  // for points: their convex hull). Networks are clipped to it.
  std::vector<Vec2> domain;

  std::uint64_t nodata_skipped = 0;      // posts skipped as nodata
  std::uint64_t invalid_skipped = 0;     // NaN / Inf heights skipped (on_bad_sample: skip)
  std::uint64_t duplicates_skipped = 0;  // duplicate x,y dropped (scattered points)

  // Window reads (read_terrain_window) only: the skipped invalid heights and conflicting
  // duplicates positioned in the window, in reading order; and, for points, how many
  // features of the whole input have no position at all (in no window; skipped).
  std::vector<SkippedSample> skipped;
  std::uint64_t unlocated_skipped = 0;
};

}  // namespace tnm
