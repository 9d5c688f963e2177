#pragma once
// LevelCanvas: a picture of one level over an area of interest, like the paper's figures
// of a lake and a river at a fine and a coarse level. Tiles are added one at a time
// (only the canvas stays in memory): each tile's triangles are rasterized with linear
// interpolation into a height grid, lakes are filled, and the networks, bridges and
// (optionally) the triangle edges are drawn into overlay masks. finish() shades the
// height grid with GDAL's hillshade (GDALDEMProcessing, multidirectional), tints it by
// height and draws the overlays in class colours: water blue, roads black, rail dark
// red, coast cyan, other networks purple; bridges as red squares.
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "model/tn_model.hpp"
#include "qa/rgb_image.hpp"

namespace tnm {

struct RenderStyle {
  bool networks = true;
  bool bridges = true;
  bool wireframe = false;
  int line_width = 0;   // network line width in pixels; 0 = from the image width
  double z_factor = 0;  // hillshade vertical exaggeration; 0 = from the terrain's slopes
};

// The class colours (also used by tests to find network pixels).
Rgb network_colour(NetworkClass c);
inline constexpr Rgb kBridgeColour{230, 0, 30};
inline constexpr Rgb kBackground{255, 255, 255};

class LevelCanvas {
 public:
  // width x height pixels over aoi (square pixels: the caller picks height for the
  // aoi's aspect; the pixel size is the larger of width/height ratios).
  LevelCanvas(const Box2& aoi, int width, int height, RenderStyle style = {});

  // Draws level `level` of the tile (ConfigError if the tile has no such level).
  void add_tile(const TNModel& model, std::size_t level);

  // The picture; z_factor > 0 overrides the style's (two panels of a comparison share
  // the first one's, so their shading matches).
  RgbImage finish(double z_factor = 0) const;
  // The vertical exaggeration finish() uses when the style leaves it at 0: the median
  // slope in view made about 17 degrees, clamped to [1, 50].
  double suggested_z_factor() const;

  int width() const { return w_; }
  int height() const { return h_; }
  double pixel_size() const { return px_; }
  // Pixel coordinates (x to the right, y down; pixel centres at +0.5) of a point.
  double to_col(double x) const { return (x - x0_) / px_; }
  double to_row(double y) const { return (y0_ - y) / px_; }

 private:
  int line_width() const;
  void draw_segment(double ax, double ay, double bx, double by, std::uint8_t value,
                    std::vector<std::uint8_t>& mask, int width, bool keep_max);

  int w_, h_;
  double px_, x0_, y0_;  // pixel size; x of the left edge, y of the top edge
  RenderStyle style_;
  std::vector<float> z_;                            // NaN = no surface
  std::vector<std::uint8_t> lake_;                  // 1 = inside a lake
  std::vector<std::uint8_t> wire_;                  // 1 = a triangle edge
  std::vector<std::uint8_t> net_;                   // 0 = none, else 1 + drawing priority of the class
  std::vector<std::pair<double, double>> bridges_;  // pixel coordinates
};

}  // namespace tnm
