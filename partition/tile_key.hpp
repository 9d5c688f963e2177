#pragma once
// Tile keys: column and row of a tile in the regular tiling grid of a domain
// (column 0 at the west, row 0 at the south). Named "C_R" in the store.
#include <compare>
#include <string>

namespace tnm {

struct TileKey {
  int col = 0;
  int row = 0;
  std::string name() const { return std::to_string(col) + "_" + std::to_string(row); }
  friend auto operator<=>(const TileKey&, const TileKey&) = default;
};

}  // namespace tnm
