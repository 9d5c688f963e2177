#pragma once
// RgbImage: an 8-bit RGB raster (row 0 at the top) with the few drawing primitives the
// renders and histograms need (thick Bresenham lines, rectangles, a 5x7 bitmap font),
// written to PNG through GDAL (MEM dataset, PNG driver CreateCopy). Everything is
// integer and deterministic: the same drawing gives the same bytes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace tnm {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

class RgbImage {
 public:
  RgbImage() = default;
  RgbImage(int width, int height, Rgb fill = {255, 255, 255});

  int width() const { return w_; }
  int height() const { return h_; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w_ && y < h_; }
  Rgb get(int x, int y) const;
  void set(int x, int y, Rgb c);  // ignored outside the image
  // Mixes c into (x, y) with weight alpha in [0, 1].
  void blend(int x, int y, Rgb c, double alpha);
  const std::vector<std::uint8_t>& bytes() const { return px_; }  // r g b, row by row

  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);  // inclusive corners, clipped
  void draw_rect(int x0, int y0, int x1, int y1, Rgb c);  // outline
  // A line from (x0, y0) to (x1, y1) in pixel coordinates (pixel centres at +0.5), drawn
  // with a square brush of `width` pixels (Bresenham).
  void draw_line(double x0, double y0, double x1, double y1, Rgb c, int width = 1);
  // Text in a 5x7 font (upper case; unknown characters as '?'), each font pixel a
  // scale x scale block, top-left corner at (x, y). Returns the width drawn.
  int draw_text(int x, int y, const std::string& text, Rgb c, int scale = 1);
  static int text_width(const std::string& text, int scale = 1) {
    return static_cast<int>(text.size()) * 6 * scale;
  }

  // Pastes src with its top-left corner at (x, y).
  void paste(const RgbImage& src, int x, int y);

 private:
  int w_ = 0, h_ = 0;
  std::vector<std::uint8_t> px_;
};

// Visits the pixels of a line from (x0, y0) to (x1, y1) (pixel coordinates, centres at
// +0.5) with a square brush of `width` pixels (Bresenham), calling plot(x, y) for each
// pixel inside a w x h raster. Coordinates far outside the raster are clamped first so
// the walk stays short.
template <class Plot>
void walk_line(double fx0, double fy0, double fx1, double fy1, int width, int w, int h, Plot&& plot) {
  const double lim = 4.0 * std::max(w, h) + 16;
  if ((fx0 < -lim && fx1 < -lim) || (fy0 < -lim && fy1 < -lim) || (fx0 > w + lim && fx1 > w + lim) ||
      (fy0 > h + lim && fy1 > h + lim) || !std::isfinite(fx0 + fy0 + fx1 + fy1))
    return;
  auto clampd = [&](double v) { return std::clamp(v, -lim, lim + std::max(w, h)); };
  int x0 = static_cast<int>(std::floor(clampd(fx0))), y0 = static_cast<int>(std::floor(clampd(fy0)));
  const int x1 = static_cast<int>(std::floor(clampd(fx1))), y1 = static_cast<int>(std::floor(clampd(fy1)));
  const int lo = -(width - 1) / 2, hi = width / 2;
  const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
  const int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    if (x0 >= -width && y0 >= -width && x0 < w + width && y0 < h + width)
      for (int oy = lo; oy <= hi; ++oy)
        for (int ox = lo; ox <= hi; ++ox) {
          const int px = x0 + ox, py = y0 + oy;
          if (px >= 0 && py >= 0 && px < w && py < h) plot(px, py);
        }
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

// Writes the image as PNG (atomically: a temporary name, then rename). Throws
// RuntimeError naming the file if GDAL cannot write it.
void write_png(const RgbImage& img, const std::filesystem::path& out);

}  // namespace tnm
