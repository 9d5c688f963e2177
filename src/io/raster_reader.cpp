// Raster terrain: every post (cell centre) of a band, reprojected to the working CRS,
// or the posts of a working-CRS window (one RasterIO of the sub-grid around it).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/terrain_readers.hpp"

namespace tnm::io_detail {
namespace {

struct Georef {
  double gt[6];
  // Cell centre of post (c, r), rotation terms included.
  Vec2 post(double c, double r) const {
    return {gt[0] + (c + 0.5) * gt[1] + (r + 0.5) * gt[2], gt[3] + (c + 0.5) * gt[4] + (r + 0.5) * gt[5]};
  }
};

Georef georef(GDALDataset& ds, const std::string& path) {
  Georef g;
  if (ds.GetGeoTransform(g.gt) != CE_None) {
    throw InputError(fmt::format("{}: raster has no geotransform (not georeferenced)", path));
  }
  if (g.gt[1] * g.gt[5] - g.gt[2] * g.gt[4] == 0) {
    throw InputError(fmt::format("{}: raster geotransform is degenerate (zero cell area)", path));
  }
  return g;
}

GDALRasterBand& band_of(GDALDataset& ds, const TerrainInput& in, const std::string& path) {
  if (in.band < 1 || in.band > ds.GetRasterCount()) {
    throw InputError(fmt::format("{}: band {} not found (the raster has {} band{})", path, in.band,
                                 ds.GetRasterCount(), ds.GetRasterCount() == 1 ? "" : "s"));
  }
  return *ds.GetRasterBand(in.band);
}

}  // namespace

HeightScale height_scale(GDALRasterBand& band, const std::string& path) {
  const GDALDataset* ds = band.GetDataset();
  const OGRSpatialReference* srs = ds ? ds->GetSpatialRef() : nullptr;
  HeightScale h;
  int has = 0;
  const double scale = band.GetScale(&has);
  if (has && std::isfinite(scale) && scale != 0) h.scale = scale;
  const double offset = band.GetOffset(&has);
  if (has && std::isfinite(offset)) h.offset = offset;
  std::string unit = band.GetUnitType() ? band.GetUnitType() : "";
  std::string u;
  for (const char c : unit) u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  while (!u.empty() && u.back() == ' ') u.pop_back();
  static const std::pair<const char*, double> kUnits[] = {{"", 1},
                                                          {"m", 1},
                                                          {"metre", 1},
                                                          {"metres", 1},
                                                          {"meter", 1},
                                                          {"meters", 1},
                                                          {"ft", 0.3048},
                                                          {"foot", 0.3048},
                                                          {"feet", 0.3048},
                                                          {"international foot", 0.3048},
                                                          {"ft (international)", 0.3048},
                                                          {"us survey foot", 1200.0 / 3937},
                                                          {"us survey feet", 1200.0 / 3937},
                                                          {"us-ft", 1200.0 / 3937},
                                                          {"ftus", 1200.0 / 3937},
                                                          {"us_survey_foot", 1200.0 / 3937},
                                                          {"foot_us", 1200.0 / 3937},
                                                          {"survey foot", 1200.0 / 3937},
                                                          {"cm", 0.01},
                                                          {"centimetre", 0.01},
                                                          {"centimeter", 0.01},
                                                          {"mm", 0.001},
                                                          {"millimetre", 0.001},
                                                          {"millimeter", 0.001},
                                                          {"dm", 0.1},
                                                          {"decimetre", 0.1}};
  bool known = false;
  std::string from = "'" + unit + "'";
  for (const auto& [name, factor] : kUnits)
    if (u == name) {
      h.to_metres = factor;
      known = true;
    }
  // No unit on the band: a compound CRS's vertical part says it (NAVD88 height (ftUS)).
  if (u.empty() && srs && (srs->IsCompound() || srs->IsVertical())) {
    const char* name = nullptr;
    const double f = srs->GetTargetLinearUnits("VERT_CS", &name);
    if (f > 0 && std::isfinite(f) && f != 1) {
      h.to_metres = f;
      from = std::string("the vertical CRS's unit '") + (name ? name : "?") + "'";
    }
  }
  std::vector<std::string> parts;
  if (h.scale != 1 || h.offset != 0)
    parts.push_back(fmt::format("the band's scale {} and offset {} applied (height = value x scale + offset)",
                                h.scale, h.offset));
  if (!known)
    parts.push_back(
        fmt::format("the band's unit '{}' is not a length unit tnm knows: heights taken as metres", unit));
  else if (h.to_metres != 1)
    parts.push_back(fmt::format("heights converted from {} to metres (x {})", from, h.to_metres));
  for (const std::string& part : parts) h.note += (h.note.empty() ? path + ": " : "; ") + part;
  return h;
}

namespace {

// Which heights are nodata: the band's value, or TerrainInput::nodata instead.
struct NodataRule {
  bool has = false;
  double value = 0;
  bool is(double v) const { return has && (v == value || (std::isnan(value) && std::isnan(v))); }
};

NodataRule nodata_rule(GDALRasterBand& band, const TerrainInput& in) {
  NodataRule n;
  int has = 0;
  n.value = band.GetNoDataValue(&has);
  n.has = has != 0;
  if (in.nodata) {
    n.has = true;
    n.value = *in.nodata;
  }
  return n;
}

void require_posts(const std::string& path, int cols, int rows) {
  if (cols < 2 || rows < 2) {
    throw InputError(
        fmt::format("{}: a raster needs at least 2 x 2 posts (window is {} x {})", path, cols, rows));
  }
}

// The rectangle through the outer post centres of w, one vertex per edge post (so
// that the reprojected outline follows the posts exactly), counterclockwise.
std::vector<Vec2> outline_of(const Georef& g, const RasterWindow& w, const Transform& tr,
                             const std::string& path) {
  std::vector<double> dx, dy;
  dx.reserve(2 * (std::size_t(w.cols) + w.rows));
  dy.reserve(dx.capacity());
  const auto add = [&](int c, int r) {
    const Vec2 p = g.post(w.col0 + c, w.row0 + r);
    dx.push_back(p.x);
    dy.push_back(p.y);
  };
  for (int c = 0; c < w.cols - 1; ++c) add(c, 0);
  for (int r = 0; r < w.rows - 1; ++r) add(w.cols - 1, r);
  for (int c = w.cols - 1; c > 0; --c) add(c, w.rows - 1);
  for (int r = w.rows - 1; r > 0; --r) add(0, r);
  tr.apply(dx, dy, path + ": domain outline");
  std::vector<Vec2> out(dx.size());
  for (std::size_t i = 0; i < dx.size(); ++i) out[i] = {dx[i], dy[i]};
  if (signed_area2(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

// The posts whose centres lie in box (raster CRS; nullopt = everything), plus one
// post on every side, clamped to the raster. cols == 0 when none can be.
RasterWindow posts_around(const Georef& g, const std::optional<Box2>& box, int cols, int rows) {
  if (!box) return RasterWindow{0, 0, cols, rows};
  double inv[6];
  if (!GDALInvGeoTransform(const_cast<double*>(g.gt), inv)) return RasterWindow{0, 0, cols, rows};
  double c_lo = std::numeric_limits<double>::infinity(), c_hi = -c_lo, r_lo = c_lo, r_hi = -c_lo;
  for (const double x : {box->min_x, box->max_x})
    for (const double y : {box->min_y, box->max_y}) {
      // Pixel coordinates; post (c, r) is at pixel (c + .5, r + .5).
      const double c = inv[0] + x * inv[1] + y * inv[2] - 0.5;
      const double r = inv[3] + x * inv[4] + y * inv[5] - 0.5;
      c_lo = std::min(c_lo, c);
      c_hi = std::max(c_hi, c);
      r_lo = std::min(r_lo, r);
      r_hi = std::max(r_hi, r);
    }
  const auto clamp_to = [](double v, int n) { return std::clamp(v, -2.0, double(n) + 1); };
  const int c0 = std::max(0, static_cast<int>(std::floor(clamp_to(c_lo, cols))) - 1);
  const int c1 = std::min(cols - 1, static_cast<int>(std::ceil(clamp_to(c_hi, cols))) + 1);
  const int r0 = std::max(0, static_cast<int>(std::floor(clamp_to(r_lo, rows))) - 1);
  const int r1 = std::min(rows - 1, static_cast<int>(std::ceil(clamp_to(r_hi, rows))) + 1);
  if (c0 > c1 || r0 > r1) return RasterWindow{};
  return RasterWindow{c0, r0, c1 - c0 + 1, r1 - r0 + 1};
}

Box2 corner_box(const Georef& g, const RasterWindow& w) {
  Box2 b;
  for (double c : {0.0, double(w.cols - 1)})
    for (double r : {0.0, double(w.rows - 1)}) {
      const Vec2 p = g.post(w.col0 + c, w.row0 + r);
      b.expand(p.x, p.y);
    }
  return b;
}

}  // namespace

TerrainInfo inspect_raster(GDALDataset& ds, const TerrainInput& in, const std::string& path) {
  TerrainInfo info;
  info.path = path;
  info.is_raster = true;
  info.crs_wkt = terrain_crs(ds.GetSpatialRef(), in, path, "raster");
  info.height_note = height_scale(band_of(ds, in, path), path).note;
  const Georef g = georef(ds, path);
  info.cols = ds.GetRasterXSize();
  info.rows = ds.GetRasterYSize();
  info.count = static_cast<std::uint64_t>(info.cols) * info.rows;
  info.extent = corner_box(g, RasterWindow{0, 0, info.cols, info.rows});
  std::copy(g.gt, g.gt + 6, info.geotransform.begin());
  info.lonlat = lonlat_box(info.extent, info.crs_wkt, path);
  return info;
}

TerrainSamples read_raster(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample) {
  return read_raster_window(ds, in, path, working_wkt, on_bad_sample,
                            RasterWindow{0, 0, ds.GetRasterXSize(), ds.GetRasterYSize()});
}

TerrainSamples read_raster_window(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                                  const std::string& working_wkt, const std::string& on_bad_sample,
                                  const RasterWindow& w) {
  const std::string crs = terrain_crs(ds.GetSpatialRef(), in, path, "raster");
  GDALRasterBand& band = band_of(ds, in, path);
  const Georef g = georef(ds, path);
  if (w.col0 < 0 || w.row0 < 0 || w.cols < 1 || w.rows < 1 || w.col0 + w.cols > ds.GetRasterXSize() ||
      w.row0 + w.rows > ds.GetRasterYSize()) {
    throw RuntimeError(fmt::format("{}: window {}+{} x {}+{} outside the {} x {} raster", path, w.col0,
                                   w.cols, w.row0, w.rows, ds.GetRasterXSize(), ds.GetRasterYSize()));
  }
  require_posts(path, w.cols, w.rows);
  const std::uint64_t n = static_cast<std::uint64_t>(w.cols) * w.rows;
  if (n >= kNone) throw InputError(fmt::format("{}: window of {} posts is too large", path, n));
  const Transform tr(crs, working_wkt, path);  // fails early for a local CRS

  std::vector<double> z(n);
  {
    GdalErrorCapture errors;
    if (band.RasterIO(GF_Read, w.col0, w.row0, w.cols, w.rows, z.data(), w.cols, w.rows, GDT_Float64, 0, 0,
                      nullptr) != CE_None) {
      throw InputError(fmt::format("{}: cannot read band {}{}", path, in.band, errors.suffix()));
    }
  }
  const NodataRule nodata = nodata_rule(band, in);
  const HeightScale height = height_scale(band, path);
  const bool fail = on_bad_sample == "fail";

  TerrainSamples s;
  s.grid_cols = w.cols;
  s.grid_rows = w.rows;
  s.post_index.assign(n, kNone);
  s.points.reserve(n - std::count_if(z.begin(), z.end(), [&](double v) { return nodata.is(v); }));
  for (int r = 0; r < w.rows; ++r) {
    for (int c = 0; c < w.cols; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * w.cols + c;
      if (nodata.is(z[k])) {
        ++s.nodata_skipped;
        continue;
      }
      const double v = height(z[k]);
      if (!std::isfinite(v)) {
        if (fail) {
          throw InputError(fmt::format("{}: invalid height {} at column {}, row {} (on_bad_sample: fail)",
                                       path, v, w.col0 + c, w.row0 + r));
        }
        ++s.invalid_skipped;
        continue;
      }
      const Vec2 p = g.post(w.col0 + c, w.row0 + r);
      s.post_index[k] = static_cast<std::uint32_t>(s.points.size());
      s.points.push_back({p.x, p.y, v});
    }
  }
  if (s.points.empty()) {
    throw InputError(fmt::format("{}: no valid sample (all nodata){}", path,
                                 s.invalid_skipped ? fmt::format(", {} NaN/Inf", s.invalid_skipped) : ""));
  }
  z = {};
  // Reproject in chunks so that the x/y buffers stay small next to the points.
  if (!tr.identity()) {
    constexpr std::size_t kChunk = 1 << 16;
    std::vector<double> xs, ys;
    for (std::size_t start = 0; start < s.points.size(); start += kChunk) {
      const std::size_t end = std::min(s.points.size(), start + kChunk);
      xs.clear();
      ys.clear();
      for (std::size_t i = start; i < end; ++i) {
        xs.push_back(s.points[i].x);
        ys.push_back(s.points[i].y);
      }
      tr.apply(xs, ys, path);
      for (std::size_t i = start; i < end; ++i) {
        s.points[i].x = xs[i - start];
        s.points[i].y = ys[i - start];
      }
    }
  }

  s.domain = outline_of(g, w, tr, path);
  return s;
}

std::vector<Vec2> raster_outline(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                                 const std::string& working_wkt) {
  const std::string crs = terrain_crs(ds.GetSpatialRef(), in, path, "raster");
  band_of(ds, in, path);
  const Georef g = georef(ds, path);
  const RasterWindow all{0, 0, ds.GetRasterXSize(), ds.GetRasterYSize()};
  require_posts(path, all.cols, all.rows);
  const Transform tr(crs, working_wkt, path);
  return outline_of(g, all, tr, path);
}

struct RasterBoxReader::Impl {
  GDALRasterBand* band = nullptr;
  Georef g;
  int cols = 0, rows = 0;
  std::string path;
  Transform tr, inverse;  // input CRS to working CRS, and back (for the window)
  NodataRule nodata;
  HeightScale height;
  int band_no = 1;

  Impl(GDALDataset& ds, const TerrainInput& in, const std::string& p, const std::string& working_wkt,
       const std::string& crs)
      : band(&band_of(ds, in, p)),
        g(georef(ds, p)),
        cols(ds.GetRasterXSize()),
        rows(ds.GetRasterYSize()),
        path(p),
        tr(crs, working_wkt, p),
        inverse(working_wkt, crs, p),
        nodata(nodata_rule(*band, in)),
        height(height_scale(*band, p)),
        band_no(in.band) {
    require_posts(path, cols, rows);
  }
};

RasterBoxReader::RasterBoxReader(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                                 const std::string& working_wkt)
    : impl_(std::make_unique<Impl>(ds, in, path, working_wkt,
                                   terrain_crs(ds.GetSpatialRef(), in, path, "raster"))) {}

RasterBoxReader::~RasterBoxReader() = default;

TerrainSamples read_raster_box(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                               const std::string& working_wkt, const std::string& on_bad_sample,
                               const Box2& box) {
  return RasterBoxReader(ds, in, path, working_wkt).read(box, on_bad_sample);
}

TerrainSamples RasterBoxReader::read(const Box2& box, const std::string& on_bad_sample) const {
  const Impl& m = *impl_;
  const Georef& g = m.g;
  const int cols = m.cols, rows = m.rows;
  const std::string& path = m.path;
  const Transform& tr = m.tr;
  const NodataRule& nodata = m.nodata;
  GDALRasterBand& band = *m.band;
  TerrainSamples s;
  if (box.empty()) return s;

  RasterWindow w = posts_around(g, map_window(box, m.inverse, path), cols, rows);
  if (w.cols == 0) return s;
  std::vector<double> z, xs, ys;
  std::vector<char> ok;
  for (;;) {
    const std::size_t n = static_cast<std::size_t>(w.cols) * w.rows;
    if (n >= kNone) throw InputError(fmt::format("{}: window of {} posts is too large", path, n));
    z.resize(n);
    {
      GdalErrorCapture errors;
      if (band.RasterIO(GF_Read, w.col0, w.row0, w.cols, w.rows, z.data(), w.cols, w.rows, GDT_Float64, 0, 0,
                        nullptr) != CE_None) {
        throw InputError(fmt::format("{}: cannot read band {}{}", path, m.band_no, errors.suffix()));
      }
    }
    // The blocks read leave GDAL's cache: a reader serves many windows (a thread's
    // tiles), and a dataset's cached blocks are otherwise freed only when it closes, so
    // they would pile up over the job up to GDAL_CACHEMAX (5 % of RAM by default).
    band.FlushCache(false);
    // Every post is positioned, nodata ones too (the counts refer to the window), with
    // read_raster_window's formula and transform call, so coordinates agree bit for bit.
    xs.resize(n);
    ys.resize(n);
    ok.resize(n);
    for (int r = 0; r < w.rows; ++r)
      for (int c = 0; c < w.cols; ++c) {
        const Vec2 p = g.post(w.col0 + c, w.row0 + r);
        xs[std::size_t(r) * w.cols + c] = p.x;
        ys[std::size_t(r) * w.cols + c] = p.y;
      }
    tr.try_apply(xs, ys, ok);
    const auto in_box = [&](int c, int r) {
      const std::size_t k = std::size_t(r) * w.cols + c;
      return ok[k] && box.contains(xs[k], ys[k]);
    };
    // The window was mapped approximately: if a post on an inner side of the sub-grid
    // is in the box, more may lie beyond it; widen that side and read again.
    bool west = false, east = false, north = false, south = false;
    for (int r = 0; r < w.rows; ++r) {
      west = west || (w.col0 > 0 && in_box(0, r));
      east = east || (w.col0 + w.cols < cols && in_box(w.cols - 1, r));
    }
    for (int c = 0; c < w.cols; ++c) {
      north = north || (w.row0 > 0 && in_box(c, 0));
      south = south || (w.row0 + w.rows < rows && in_box(c, w.rows - 1));
    }
    if (!(west || east || north || south)) break;
    const int gc = std::max(2, w.cols / 4), gr = std::max(2, w.rows / 4);
    const int c0 = west ? std::max(0, w.col0 - gc) : w.col0;
    const int c1 = east ? std::min(cols, w.col0 + w.cols + gc) : w.col0 + w.cols;
    const int r0 = north ? std::max(0, w.row0 - gr) : w.row0;
    const int r1 = south ? std::min(rows, w.row0 + w.rows + gr) : w.row0 + w.rows;
    spdlog::debug("{}: window grown to columns {}..{}, rows {}..{}", path, c0, c1 - 1, r0, r1 - 1);
    w = RasterWindow{c0, r0, c1 - c0, r1 - r0};
  }

  const bool fail = on_bad_sample == "fail";
  s.grid_col0 = w.col0;
  s.grid_row0 = w.row0;
  s.grid_cols = w.cols;
  s.grid_rows = w.rows;
  s.post_index.assign(z.size(), kNone);
  for (int r = 0; r < w.rows; ++r) {
    for (int c = 0; c < w.cols; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * w.cols + c;
      const double v = nodata.is(z[k]) ? z[k] : m.height(z[k]);
      const bool valid = !nodata.is(z[k]) && std::isfinite(v);
      if (!ok[k]) {
        // read_terrain transforms every valid post and fails on any it cannot.
        if (!valid) continue;
        const Vec2 p = g.post(w.col0 + c, w.row0 + r);
        throw InputError(
            fmt::format("{}: cannot transform the post at column {}, row {} ({}, {}) to the "
                        "working CRS",
                        path, w.col0 + c, w.row0 + r, p.x, p.y));
      }
      if (!box.contains(xs[k], ys[k])) continue;
      if (nodata.is(z[k])) {
        ++s.nodata_skipped;
        continue;
      }
      if (!valid) {
        if (fail) {
          throw InputError(fmt::format("{}: invalid height {} at column {}, row {} (on_bad_sample: fail)",
                                       path, v, w.col0 + c, w.row0 + r));
        }
        ++s.invalid_skipped;
        s.skipped.push_back({{xs[k], ys[k]}, SkippedSample::Fault::invalid_height});
        continue;
      }
      s.post_index[k] = static_cast<std::uint32_t>(s.points.size());
      s.points.push_back({xs[k], ys[k], v});
    }
  }
  return s;
}

}  // namespace tnm::io_detail
