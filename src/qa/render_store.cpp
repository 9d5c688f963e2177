#include "qa/render_store.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "partition/tile_key.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;

Box2 store_extent(const fs::path& store, const Manifest& m) {
  if (m.tiling) return {m.tiling->x0, m.tiling->y0, m.tiling->x_end, m.tiling->y_end};
  Box2 box;
  for (const ManifestTile& t : m.tiles) box.expand(read_tile(store / t.file).points.bounds());
  return box;
}

std::pair<int, int> panel_size(const Box2& aoi, int width) {
  const double aspect = aoi.width() > 0 ? aoi.height() / aoi.width() : 1;
  const int h = static_cast<int>(std::lround(width * aspect));
  return {width, std::clamp(h, 1, 4 * width)};
}

std::string level_label(const Manifest& m, std::size_t k) {
  if (k >= m.levels.size()) return fmt::format("LEVEL {}", k);
  return fmt::format("LEVEL {}  TOL {:g} M", k, m.levels[k].tolerance);
}

void draw_marker(RgbImage& img, double col, double row) {
  const int cx = static_cast<int>(std::floor(col)), cy = static_cast<int>(std::floor(row));
  const Rgb ring{255, 0, 200};
  for (int d = -9; d <= 9; ++d) {
    if (std::abs(d) < 3) continue;
    for (int t = 0; t < 2; ++t) {
      img.set(cx + d, cy + d + t, ring);
      img.set(cx + d, cy - d + t, ring);
    }
  }
}

RgbImage compose_panels(const std::vector<RgbImage>& panels, const std::vector<std::string>& labels) {
  const int gap = panels.size() > 1 ? 8 : 0;
  int w = 0, h = 0;
  for (const RgbImage& p : panels) {
    w += p.width();
    h = std::max(h, p.height());
  }
  w += gap * static_cast<int>(panels.size() > 0 ? panels.size() - 1 : 0);
  RgbImage out(std::max(1, w), std::max(1, h), {255, 255, 255});
  int x = 0;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    out.paste(panels[i], x, 0);
    if (i < labels.size() && !labels[i].empty()) {
      const int s = panels[i].width() >= 600 ? 2 : 1;
      const int tw = RgbImage::text_width(labels[i], s);
      out.fill_rect(x + 4, 4, x + 4 + tw + 6, 4 + 7 * s + 6, {255, 255, 255});
      out.draw_rect(x + 4, 4, x + 4 + tw + 6, 4 + 7 * s + 6, {90, 90, 90});
      out.draw_text(x + 8, 8, labels[i], {20, 20, 20}, s);
    }
    x += panels[i].width() + gap;
  }
  return out;
}

RgbImage render_store(const fs::path& store, const RenderRequest& req) {
  const Manifest m = read_manifest(store);
  if (req.levels.empty() || req.levels.size() > 2)
    throw ConfigError("render: give one level (--level K) or two (--compare K1,K2)");
  for (const std::size_t k : req.levels)
    if (k >= m.levels.size())
      throw ConfigError(fmt::format("render: level {} is out of range (expected 0..{}; 0 is the coarsest)", k,
                                    m.levels.size() - 1));
  const Box2 aoi = req.aoi ? *req.aoi : store_extent(store, m);
  if (aoi.empty() || !(aoi.width() > 0) || !(aoi.height() > 0))
    throw ConfigError(
        fmt::format("render: the area {},{},{},{} is empty (expected minx,miny,maxx,maxy with min < max)",
                    aoi.min_x, aoi.min_y, aoi.max_x, aoi.max_y));
  const auto [w, h] = panel_size(aoi, req.width);
  std::vector<LevelCanvas> canvases;
  for (std::size_t i = 0; i < req.levels.size(); ++i) canvases.emplace_back(aoi, w, h, req.style);
  for (const ManifestTile& t : m.tiles) {
    if (m.tiling) {
      // Only the tiles that meet the area (their rectangle, with a margin of a pixel).
      const auto& g = *m.tiling;
      const double x0 = g.x0 + t.col * g.size_x, y0 = g.y0 + t.row * g.size_y;
      const double x1 = t.col + 1 >= g.cols ? g.x_end : x0 + g.size_x;
      const double y1 = t.row + 1 >= g.rows ? g.y_end : y0 + g.size_y;
      if (!Box2{x0, y0, x1, y1}.intersects(aoi.inflated(canvases[0].pixel_size()))) continue;
    }
    const TNModel model = read_tile(store / t.file);
    for (std::size_t i = 0; i < req.levels.size(); ++i) canvases[i].add_tile(model, req.levels[i]);
  }
  std::vector<RgbImage> panels;
  std::vector<std::string> labels;
  const double zf = req.style.z_factor > 0 ? req.style.z_factor : canvases[0].suggested_z_factor();
  for (std::size_t i = 0; i < canvases.size(); ++i) {
    panels.push_back(canvases[i].finish(zf));
    if (req.marker)
      draw_marker(panels.back(), canvases[i].to_col(req.marker->x), canvases[i].to_row(req.marker->y));
    labels.push_back(req.labels ? level_label(m, req.levels[i]) : "");
  }
  return compose_panels(panels, labels);
}

}  // namespace tnm
