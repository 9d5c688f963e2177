#include "qa/level_canvas.hpp"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <gdal_utils.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>

#include "core/error.hpp"
#include "qa/lake_regions.hpp"

namespace tnm {
namespace {

// Drawing priority of a class (higher is drawn over lower where lines meet).
int priority(NetworkClass c) {
  switch (c) {
    case NetworkClass::other:
      return 0;
    case NetworkClass::coast:
      return 1;
    case NetworkClass::lake:
      return 2;
    case NetworkClass::river:
      return 3;
    case NetworkClass::rail:
      return 4;
    case NetworkClass::road:
      return 5;
  }
  return 0;
}
constexpr std::array<NetworkClass, 6> kByPriority = {NetworkClass::other, NetworkClass::coast,
                                                     NetworkClass::lake,  NetworkClass::river,
                                                     NetworkClass::rail,  NetworkClass::road};

Rgb scale(Rgb c, double f) {
  auto s = [&](std::uint8_t v) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(v * f), 0L, 255L));
  };
  return {s(c.r), s(c.g), s(c.b)};
}

// Hypsometric tint, t in [0, 1] from the lowest to the highest height in view.
Rgb tint(double t) {
  struct Stop {
    double t;
    Rgb c;
  };
  static constexpr Stop stops[] = {
      {0.0, {92, 140, 84}}, {0.35, {190, 182, 124}}, {0.7, {156, 116, 86}}, {1.0, {238, 236, 232}}};
  t = std::clamp(t, 0.0, 1.0);
  for (std::size_t i = 1; i < std::size(stops); ++i)
    if (t <= stops[i].t) {
      const double u = (t - stops[i - 1].t) / (stops[i].t - stops[i - 1].t);
      auto mix = [&](std::uint8_t a, std::uint8_t b) {
        return static_cast<std::uint8_t>(std::lround(a + (b - a) * u));
      };
      return {mix(stops[i - 1].c.r, stops[i].c.r), mix(stops[i - 1].c.g, stops[i].c.g),
              mix(stops[i - 1].c.b, stops[i].c.b)};
    }
  return stops[std::size(stops) - 1].c;
}

}  // namespace

Rgb network_colour(NetworkClass c) {
  switch (c) {
    case NetworkClass::river:
    case NetworkClass::lake:
      return {20, 90, 220};
    case NetworkClass::road:
      return {0, 0, 0};
    case NetworkClass::rail:
      return {140, 0, 0};
    case NetworkClass::coast:
      return {0, 200, 220};
    case NetworkClass::other:
      return {150, 50, 170};
  }
  return {150, 50, 170};
}

LevelCanvas::LevelCanvas(const Box2& aoi, int width, int height, RenderStyle style)
    : w_(std::max(1, width)), h_(std::max(1, height)), style_(style) {
  px_ = std::max(aoi.width() / w_, aoi.height() / h_);
  if (!(px_ > 0) || !std::isfinite(px_)) px_ = 1;
  // Centre the aoi in the canvas.
  x0_ = 0.5 * (aoi.min_x + aoi.max_x) - 0.5 * w_ * px_;
  y0_ = 0.5 * (aoi.min_y + aoi.max_y) + 0.5 * h_ * px_;
  const std::size_t n = static_cast<std::size_t>(w_) * h_;
  z_.assign(n, std::numeric_limits<float>::quiet_NaN());
  lake_.assign(n, 0);
  wire_.assign(n, 0);
  net_.assign(n, 0);
}

int LevelCanvas::line_width() const {
  return style_.line_width > 0 ? style_.line_width : std::max(1, (w_ + 350) / 700);
}

void LevelCanvas::draw_segment(double ax, double ay, double bx, double by, std::uint8_t value,
                               std::vector<std::uint8_t>& mask, int width, bool keep_max) {
  walk_line(to_col(ax), to_row(ay), to_col(bx), to_row(by), width, w_, h_, [&](int x, int y) {
    std::uint8_t& m = mask[static_cast<std::size_t>(y) * w_ + x];
    m = keep_max ? std::max(m, value) : value;
  });
}

void LevelCanvas::add_tile(const TNModel& model, std::size_t level) {
  if (level >= model.levels.size())
    throw ConfigError(
        fmt::format("render: the tile has no level {} (it has 0..{})", level, model.levels.size() - 1));
  const Level& lv = model.levels[level];
  const Mesh& mesh = lv.mesh;
  const auto& P = model.points;
  const LakeRegions lakes = find_lake_regions(model, level);

  // Triangles: heights at pixel centres by linear interpolation.
  const double view_x1 = x0_ + w_ * px_, view_y0 = y0_ - h_ * px_;
  for (TriangleId t = 0; t < mesh.num_triangles(); ++t) {
    const Vec3 &a = P[mesh.vertex(t, 0)], &b = P[mesh.vertex(t, 1)], &c = P[mesh.vertex(t, 2)];
    const double minx = std::min({a.x, b.x, c.x}), maxx = std::max({a.x, b.x, c.x});
    const double miny = std::min({a.y, b.y, c.y}), maxy = std::max({a.y, b.y, c.y});
    if (maxx < x0_ || minx > view_x1 || maxy < view_y0 || miny > y0_) continue;
    const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (det == 0) continue;
    const bool lake = lakes.region[t] != kNone;
    const int i0 = std::max(0, static_cast<int>(std::floor(to_col(minx) - 0.5)));
    const int i1 = std::min(w_ - 1, static_cast<int>(std::ceil(to_col(maxx) - 0.5)));
    const int j0 = std::max(0, static_cast<int>(std::floor(to_row(maxy) - 0.5)));
    const int j1 = std::min(h_ - 1, static_cast<int>(std::ceil(to_row(miny) - 0.5)));
    for (int j = j0; j <= j1; ++j) {
      const double y = y0_ - (j + 0.5) * px_;
      for (int i = i0; i <= i1; ++i) {
        const double x = x0_ + (i + 0.5) * px_;
        const double l1 = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
        const double l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
        const double l0 = 1 - l1 - l2;
        if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
        const std::size_t p = static_cast<std::size_t>(j) * w_ + i;
        z_[p] = static_cast<float>(l0 * a.z + l1 * b.z + l2 * c.z);
        lake_[p] = lake;
      }
    }
  }
  if (style_.wireframe)
    for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h) {
      const HalfEdgeId tw = mesh.twin(h);
      if (tw != kNone && tw < h) continue;
      const Vec3 &a = P[mesh.origin(h)], &b = P[mesh.dest(h)];
      draw_segment(a.x, a.y, b.x, b.y, 1, wire_, 1, false);
    }
  if (style_.networks)
    for (std::size_t n = 0; n < model.networks.size() && n < lv.chains.size(); ++n) {
      const auto value = static_cast<std::uint8_t>(1 + priority(model.networks[n].cls));
      const LinkChains& ch = lv.chains[n];
      for (LinkId l = 0; l < ch.num_links(); ++l) {
        const auto c = ch.chain(l);
        for (std::size_t i = 0; i + 1 < c.size(); ++i)
          draw_segment(P[c[i]].x, P[c[i]].y, P[c[i + 1]].x, P[c[i + 1]].y, value, net_, line_width(), true);
      }
    }
  if (style_.bridges)
    for (const Bridge& b : model.bridges)
      if (b.vertex < P.size()) bridges_.push_back({to_col(P[b.vertex].x), to_row(P[b.vertex].y)});
}

double LevelCanvas::suggested_z_factor() const {
  // Vertical exaggeration that gives the median slope in view about 17 degrees, so a
  // flat plain and a mountain range both show their relief.
  std::vector<float> g;
  for (int j = 0; j + 1 < h_; ++j)
    for (int i = 0; i + 1 < w_; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * w_ + i;
      const float z = z_[p], zx = z_[p + 1], zy = z_[p + w_];
      if (std::isnan(z) || std::isnan(zx) || std::isnan(zy)) continue;
      g.push_back(static_cast<float>(std::hypot(zx - z, zy - z) / px_));
    }
  if (g.empty()) return 1;
  std::nth_element(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(g.size() / 2), g.end());
  const double med = g[g.size() / 2];
  return med > 0 ? std::clamp(0.3 / med, 1.0, 50.0) : 1.0;
}

RgbImage LevelCanvas::finish(double z_factor) const {
  RgbImage img(w_, h_, kBackground);
  const std::size_t n = z_.size();
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (const float z : z_)
    if (!std::isnan(z)) {
      zmin = std::min<double>(zmin, z);
      zmax = std::max<double>(zmax, z);
    }
  std::vector<std::uint8_t> shade(n, 0);
  if (zmin <= zmax) {
    static std::once_flag registered;
    std::call_once(registered, [] { GDALAllRegister(); });
    const float nodata = std::numeric_limits<float>::lowest();
    std::vector<float> band(z_);
    for (float& z : band)
      if (std::isnan(z)) z = nodata;
    GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
    GDALDatasetUniquePtr src(mem->Create("", w_, h_, 1, GDT_Float32, nullptr));
    double gt[6] = {x0_, px_, 0, y0_, 0, -px_};
    src->SetGeoTransform(gt);
    GDALRasterBand* b = src->GetRasterBand(1);
    b->SetNoDataValue(nodata);
    if (b->RasterIO(GF_Write, 0, 0, w_, h_, band.data(), w_, h_, GDT_Float32, 0, 0, nullptr) != CE_None)
      throw RuntimeError("render: cannot fill the height grid");
    const double zf = z_factor > 0 ? z_factor : style_.z_factor > 0 ? style_.z_factor : suggested_z_factor();
    const std::string zs = fmt::format("{:.6g}", zf);
    const char* argv[] = {"-of", "MEM", "-compute_edges", "-multidirectional", "-z", zs.c_str(), nullptr};
    GDALDEMProcessingOptions* opt = GDALDEMProcessingOptionsNew(const_cast<char**>(argv), nullptr);
    int usage_error = 0;
    GDALDatasetH out =
        GDALDEMProcessing("", GDALDataset::ToHandle(src.get()), "hillshade", nullptr, opt, &usage_error);
    GDALDEMProcessingOptionsFree(opt);
    if (!out) throw RuntimeError(fmt::format("render: GDAL hillshade failed ({})", CPLGetLastErrorMsg()));
    GDALDatasetUniquePtr shaded(GDALDataset::FromHandle(out));
    if (shaded->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, w_, h_, shade.data(), w_, h_, GDT_Byte, 0, 0,
                                           nullptr) != CE_None)
      throw RuntimeError("render: cannot read the hillshade");
  }
  const double range = zmax > zmin ? zmax - zmin : 1;
  for (int j = 0; j < h_; ++j)
    for (int i = 0; i < w_; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * w_ + i;
      if (std::isnan(z_[p])) continue;
      const double s = shade[p] / 255.0;
      if (lake_[p])
        img.set(i, j, scale({150, 192, 238}, 0.88 + 0.12 * s));
      else
        img.set(i, j, scale(tint((z_[p] - zmin) / range), 0.35 + 0.75 * s));
      if (wire_[p]) img.blend(i, j, {30, 30, 30}, 0.5);
    }
  for (std::size_t p = 0; p < n; ++p)
    if (net_[p])
      img.set(static_cast<int>(p % w_), static_cast<int>(p / w_), network_colour(kByPriority[net_[p] - 1]));
  const int r = std::max(3, 2 * line_width() + 2);
  for (const auto& [bx, by] : bridges_) {
    const int cx = static_cast<int>(std::floor(bx)), cy = static_cast<int>(std::floor(by));
    img.draw_rect(cx - r, cy - r, cx + r, cy + r, kBridgeColour);
    img.draw_rect(cx - r + 1, cy - r + 1, cx + r - 1, cy + r - 1, kBridgeColour);
  }
  return img;
}

}  // namespace tnm
