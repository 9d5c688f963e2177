#pragma once
// Borders and corners of a tiling. A vertical border V c r lies on x = line_x(c)
// between tiles (c-1, r) and (c, r), from line_y(r) to line_y(r+1); a horizontal
// border H c r lies on y = line_y(r) between (c, r-1) and (c, r). Borders with c == 0
// or c == cols (r == 0 or r == rows) are on the domain edge and have one tile.
#include <compare>
#include <string>
#include <vector>

#include "partition/tiling_scheme.hpp"

namespace tnm {

enum class BorderAxis : std::uint8_t { vertical = 0, horizontal = 1 };

struct BorderKey {
  BorderAxis axis = BorderAxis::vertical;
  int col = 0, row = 0;
  std::string name() const {
    return std::string(axis == BorderAxis::vertical ? "V_" : "H_") + std::to_string(col) + "_" + std::to_string(row);
  }
  friend auto operator<=>(const BorderKey&, const BorderKey&) = default;
};

struct CornerKey {
  int col = 0, row = 0;  // at (line_x(col), line_y(row))
  friend auto operator<=>(const CornerKey&, const CornerKey&) = default;
};

// The four borders of a tile: west, east, south, north.
inline std::vector<BorderKey> tile_borders(const TileKey& t) {
  return {{BorderAxis::vertical, t.col, t.row}, {BorderAxis::vertical, t.col + 1, t.row},
          {BorderAxis::horizontal, t.col, t.row}, {BorderAxis::horizontal, t.col, t.row + 1}};
}

// Every border of the scheme in canonical order (vertical first, then horizontal).
inline std::vector<BorderKey> all_borders(const TilingScheme& s) {
  std::vector<BorderKey> out;
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c <= s.cols; ++c) out.push_back({BorderAxis::vertical, c, r});
  for (int r = 0; r <= s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) out.push_back({BorderAxis::horizontal, c, r});
  return out;
}

// The segment a border covers: (a, b) with a < b along the border.
inline std::pair<Vec2, Vec2> border_segment(const TilingScheme& s, const BorderKey& b) {
  if (b.axis == BorderAxis::vertical)
    return {{s.line_x(b.col), s.line_y(b.row)}, {s.line_x(b.col), s.line_y(b.row + 1)}};
  return {{s.line_x(b.col), s.line_y(b.row)}, {s.line_x(b.col + 1), s.line_y(b.row)}};
}

}  // namespace tnm
