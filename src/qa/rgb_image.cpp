#include "qa/rgb_image.hpp"

#include <gdal_priv.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "core/error.hpp"

namespace tnm {
namespace {

// 5x7 glyphs, one string of 7 rows x 5 columns per character ('#' = ink).
const std::map<char, const char*>& font() {
  static const std::map<char, const char*> f = {
      {'0', " ### #   ##  ### # ###  ##   # ### "}, {'1', "  #   ##    #    #    #    #   ### "},
      {'2', " ### #   #    #   #   #   #   #####"}, {'3', "#####   #   #     #     ##   # ### "},
      {'4', "   #   ##  # # #  # #####   #    # "}, {'5', "######    ####     #    ##   # ### "},
      {'6', "  ##  #   #    #### #   ##   # ### "}, {'7', "#####    #   #   #   #    #    #   "},
      {'8', " ### #   ##   # ### #   ##   # ### "}, {'9', " ### #   ##   # ####    #   #  ##  "},
      {'A', " ### #   ##   #######   ##   ##   #"}, {'B', "#### #   ##   ##### #   ##   ##### "},
      {'C', " ### #   ##    #    #    #   # ### "}, {'D', "###  #  # #   ##   ##   ##  # ###  "},
      {'E', "######    #    #### #    #    #####"}, {'F', "######    #    #### #    #    #    "},
      {'G', " ### #   ##    # ####   ##   # ####"}, {'H', "#   ##   ##   #######   ##   ##   #"},
      {'I', " ###   #    #    #    #    #   ### "}, {'J', "  ###   #    #    #    # #  #  ##  "},
      {'K', "#   ##  # # #  ##   # #  #  # #   #"}, {'L', "#    #    #    #    #    #    #####"},
      {'M', "#   ### ### # ## # ##   ##   ##   #"}, {'N', "#   ##   ###  ## # ##  ###   ##   #"},
      {'O', " ### #   ##   ##   ##   ##   # ### "}, {'P', "#### #   ##   ##### #    #    #    "},
      {'Q', " ### #   ##   ##   ## # ##  #  ## #"}, {'R', "#### #   ##   ##### # #  #  # #   #"},
      {'S', " #####    #     ###     #    ##### "}, {'T', "#####  #    #    #    #    #    #  "},
      {'U', "#   ##   ##   ##   ##   ##   # ### "}, {'V', "#   ##   ##   ##   ##   # # #   #  "},
      {'W', "#   ##   ##   ## # ## # ## # # # # "}, {'X', "#   ##   # # #   #   # # #   ##   #"},
      {'Y', "#   ##   # # #   #    #    #    #  "}, {'Z', "#####    #   #   #   #   #    #####"},
      {' ', "                                   "}, {'.', "                          ##   ##  "},
      {',', "                     ##    #   #   "}, {'-', "               #####               "},
      {'+', "       #    #  #####  #    #       "}, {':', "      ##   ##        ##   ##       "},
      {'=', "          #####     #####          "}, {'(', "   #   #   #    #    #     #     # "},
      {')', " #     #     #    #    #   #   #   "}, {'/', "    #    #   #   #   #   #    #    "},
      {'%', "##   ##  #   #   #   #   #  ##   ##"}, {'_', "                              #####"},
      {'?', " ### #   #    #   #   #         #  "}, {'>', " #     #     #     #   #   #   #   "},
      {'<', "   #   #   #   #     #     #     # "}, {'\'', "  #    #   #                       "},
  };
  return f;
}

}  // namespace

RgbImage::RgbImage(int width, int height, Rgb fill) : w_(std::max(0, width)), h_(std::max(0, height)) {
  px_.resize(static_cast<std::size_t>(w_) * h_ * 3);
  for (std::size_t i = 0; i < px_.size(); i += 3) {
    px_[i] = fill.r;
    px_[i + 1] = fill.g;
    px_[i + 2] = fill.b;
  }
}

Rgb RgbImage::get(int x, int y) const {
  if (!inside(x, y)) return {};
  const std::size_t i = (static_cast<std::size_t>(y) * w_ + x) * 3;
  return {px_[i], px_[i + 1], px_[i + 2]};
}

void RgbImage::set(int x, int y, Rgb c) {
  if (!inside(x, y)) return;
  const std::size_t i = (static_cast<std::size_t>(y) * w_ + x) * 3;
  px_[i] = c.r;
  px_[i + 1] = c.g;
  px_[i + 2] = c.b;
}

void RgbImage::blend(int x, int y, Rgb c, double a) {
  if (!inside(x, y)) return;
  const Rgb o = get(x, y);
  auto mix = [&](std::uint8_t p, std::uint8_t q) {
    return static_cast<std::uint8_t>(std::lround(p * (1 - a) + q * a));
  };
  set(x, y, {mix(o.r, c.r), mix(o.g, c.g), mix(o.b, c.b)});
}

void RgbImage::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, w_ - 1);
  y1 = std::min(y1, h_ - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) set(x, y, c);
}

void RgbImage::draw_rect(int x0, int y0, int x1, int y1, Rgb c) {
  fill_rect(x0, y0, x1, y0, c);
  fill_rect(x0, y1, x1, y1, c);
  fill_rect(x0, y0, x0, y1, c);
  fill_rect(x1, y0, x1, y1, c);
}

void RgbImage::draw_line(double x0, double y0, double x1, double y1, Rgb c, int width) {
  walk_line(x0, y0, x1, y1, width, w_, h_, [&](int x, int y) { set(x, y, c); });
}

int RgbImage::draw_text(int x, int y, const std::string& text, Rgb c, int scale) {
  const auto& f = font();
  int cx = x;
  for (char ch : text) {
    const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const auto it = f.find(u);
    const char* g = it == f.end() ? f.at('?') : it->second;
    for (int r = 0; r < 7; ++r)
      for (int col = 0; col < 5; ++col)
        if (g[r * 5 + col] == '#')
          fill_rect(cx + col * scale, y + r * scale, cx + col * scale + scale - 1, y + r * scale + scale - 1,
                    c);
    cx += 6 * scale;
  }
  return cx - x;
}

void RgbImage::paste(const RgbImage& src, int x, int y) {
  for (int j = 0; j < src.height(); ++j)
    for (int i = 0; i < src.width(); ++i) set(x + i, y + j, src.get(i, j));
}

void write_png(const RgbImage& img, const std::filesystem::path& out) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  if (img.width() <= 0 || img.height() <= 0)
    throw RuntimeError(out.string() + ": cannot write an empty image");
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDriver* png = GetGDALDriverManager()->GetDriverByName("PNG");
  if (!mem || !png) throw RuntimeError(out.string() + ": GDAL has no MEM or PNG driver");
  GDALDatasetUniquePtr ds(mem->Create("", img.width(), img.height(), 3, GDT_Byte, nullptr));
  if (!ds) throw RuntimeError(out.string() + ": cannot create the image in memory");
  // Pixel-interleaved buffer: band b starts at byte b, pixels 3 bytes apart.
  auto* data = const_cast<std::uint8_t*>(img.bytes().data());
  int bands[3] = {1, 2, 3};
  if (ds->RasterIO(GF_Write, 0, 0, img.width(), img.height(), data, img.width(), img.height(), GDT_Byte, 3,
                   bands, 3, static_cast<GSpacing>(img.width()) * 3, 1, nullptr) != CE_None)
    throw RuntimeError(out.string() + ": cannot fill the image");
  const std::filesystem::path tmp = out.string() + ".tmp." + std::to_string(::getpid()) + ".png";
  {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    GDALDatasetUniquePtr written(png->CreateCopy(tmp.c_str(), ds.get(), FALSE, nullptr, nullptr, nullptr));
    CPLPopErrorHandler();
    if (!written) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw RuntimeError(out.string() + ": cannot write PNG (" + CPLGetLastErrorMsg() + ")");
    }
  }
  std::error_code ec;
  std::filesystem::remove(tmp.string() + ".aux.xml", ec);
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw RuntimeError(out.string() + ": cannot write PNG (rename: " + ec.message() + ")");
  }
}

}  // namespace tnm
