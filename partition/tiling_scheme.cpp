#include "partition/tiling_scheme.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace tnm {

TileKey TilingScheme::tile_of(double x, double y) const {
  auto index = [](double v, double origin, double size, int n, auto line) {
    int i = size > 0 ? static_cast<int>(std::floor((v - origin) / size)) : 0;
    i = std::clamp(i, 0, n - 1);
    while (i + 1 < n && v >= line(i + 1)) ++i;
    while (i > 0 && v < line(i)) --i;
    return i;
  };
  return {index(x, x0, size_x, cols, [this](int c) { return line_x(c); }),
          index(y, y0, size_y, rows, [this](int r) { return line_y(r); })};
}

std::vector<TileKey> TilingScheme::tiles() const {
  std::vector<TileKey> out;
  out.reserve(num_tiles());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out.push_back({c, r});
  return out;
}

TilingScheme make_tiling(const Box2& domain, double tile_size, const std::optional<PostLattice>& posts) {
  if (domain.empty()) throw RuntimeError("tiling: the domain is empty");
  TilingScheme s;
  s.x0 = domain.min_x;
  s.y0 = domain.min_y;
  s.x_end = domain.max_x;
  s.y_end = domain.max_y;
  double sx = tile_size, sy = tile_size;
  if (posts && posts->dx > 0 && posts->dy > 0) {
    s.x0 = posts->x_first;
    s.y0 = posts->y_first;
    s.x_end = posts->x_first + (posts->cols - 1) * posts->dx;
    s.y_end = posts->y_first + (posts->rows - 1) * posts->dy;
    if (tile_size > 0) {
      sx = std::max(1.0, std::round(tile_size / posts->dx)) * posts->dx;
      sy = std::max(1.0, std::round(tile_size / posts->dy)) * posts->dy;
    }
  }
  const double w = s.x_end - s.x0, h = s.y_end - s.y0;
  if (tile_size <= 0 || sx <= 0) {
    s.size_x = std::max(w, 1e-9);
    s.size_y = std::max(h, 1e-9);
    s.cols = s.rows = 1;
    return s;
  }
  s.size_x = sx;
  s.size_y = sy;
  // A last sliver thinner than 1e-6 of a tile is merged into the previous tile.
  const double cols = std::max(1.0, std::ceil(w / sx - 1e-6)), rows = std::max(1.0, std::ceil(h / sy - 1e-6));
  constexpr double kMaxTiles = 1e7;
  if (!(cols * rows <= kMaxTiles))
    throw ConfigError(
        fmt::format("tiling.tile_size {}: the {:.6g} x {:.6g} domain would be cut into {} tiles "
                    "(at most {:.0e}; expected a larger tile_size, or 0 for one tile)",
                    tile_size, w, h,
                    std::isfinite(cols * rows) ? fmt::format("{:.3g}", cols * rows) : "too many", kMaxTiles));
  s.cols = static_cast<int>(cols);
  s.rows = static_cast<int>(rows);
  return s;
}

}  // namespace tnm
