#pragma once
// render_store: `tnm render` — a hillshaded picture of one level of a store with its
// networks (qa/level_canvas.hpp), or two levels side by side with the same area and
// scale (--compare). Tiles are read one at a time, and only those that meet the area.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "qa/level_canvas.hpp"
#include "qa/rgb_image.hpp"
#include "store/manifest.hpp"

namespace tnm {

struct RenderRequest {
  std::vector<std::size_t> levels;  // one level, or two (side by side, left to right)
  std::optional<Box2> aoi;          // area in the working CRS; default the store's extent
  int width = 1024;                 // pixels per panel; the height follows the area's aspect
  RenderStyle style;
  bool labels = true;          // "LEVEL K  TOL E M" in each panel's corner
  std::optional<Vec2> marker;  // a place to mark with a cross (e.g. the largest error)
};

// The store's extent: its tiling grid, or the union of its tiles' points (read once).
Box2 store_extent(const std::filesystem::path& store, const Manifest& m);
// Pixels of a panel of `width` over aoi: (width, height) with the aoi's aspect (height
// at least 1 and at most 4 x width).
std::pair<int, int> panel_size(const Box2& aoi, int width);

// Throws ConfigError for a level the store lacks, an empty area, or more than two levels;
// RuntimeError for an unreadable store.
RgbImage render_store(const std::filesystem::path& store, const RenderRequest& req);

// Panels side by side (8 px apart), each labelled at its top-left corner; a marker is
// drawn at the same place in each. Used by render_store and by the QA report.
RgbImage compose_panels(const std::vector<RgbImage>& panels, const std::vector<std::string>& labels);
void draw_marker(RgbImage& img, double col, double row);

// "LEVEL 3  TOL 10 M" for level k of the manifest.
std::string level_label(const Manifest& m, std::size_t k);

}  // namespace tnm
