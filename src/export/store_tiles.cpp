#include "export/store_tiles.hpp"

#include "store/manifest.hpp"

namespace tnm {

StoreTiles store_tiles(const std::filesystem::path& store, const std::optional<Box2>& bounds,
                       std::optional<std::size_t> level) {
  const Manifest m = read_manifest(store);
  StoreTiles out;
  out.total = m.tiles.size();
  out.crs_wkt = m.crs_wkt;
  std::vector<std::filesystem::path> files;
  for (const ManifestTile& t : m.tiles) {
    if (bounds && m.tiling) {
      const ManifestTiling& g = *m.tiling;
      const auto line_x = [&](int c) { return c >= g.cols ? g.x_end : g.x0 + c * g.size_x; };
      const auto line_y = [&](int r) { return r >= g.rows ? g.y_end : g.y0 + r * g.size_y; };
      const Box2 box{line_x(t.col), line_y(t.row), line_x(t.col + 1), line_y(t.row + 1)};
      if (!box.intersects(*bounds)) continue;
    }
    files.push_back(store / t.file);
  }
  out.tiles = tiles_from_files(std::move(files), level);
  return out;
}

}  // namespace tnm
