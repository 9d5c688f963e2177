#pragma once
// The tiles of a store that an export reads: all of them, or those whose box (from the
// manifest's tiling section) meets an AOI's bounds.
#include <filesystem>
#include <optional>
#include <string>

#include "core/geometry.hpp"
#include "export/export_tiles.hpp"

namespace tnm {

struct StoreTiles {
  ExportTiles tiles;      // read one at a time from <store>/tiles/C_R.tnt when visited
  std::size_t total = 0;  // tiles in the store
  std::string crs_wkt;    // the store's working CRS (manifest)
};

// Tile (col, row)'s box is [x0 + col*size_x, next line] x [y0 + row*size_y, next line],
// the last line being x_end / y_end; a tile is read when its closed box meets the closed
// `bounds`. A store without a tiling section (one tile) is always read whole.
// RuntimeError if the store has no readable manifest. level: an export of that level
// only (tiles_from_files).
StoreTiles store_tiles(const std::filesystem::path& store, const std::optional<Box2>& bounds = std::nullopt,
                       std::optional<std::size_t> level = std::nullopt);

}  // namespace tnm
