// Raster terrain: every post (cell centre) of a band, reprojected to the working CRS.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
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
  band_of(ds, in, path);
  const Georef g = georef(ds, path);
  info.cols = ds.GetRasterXSize();
  info.rows = ds.GetRasterYSize();
  info.count = static_cast<std::uint64_t>(info.cols) * info.rows;
  info.extent = corner_box(g, RasterWindow{0, 0, info.cols, info.rows});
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
  if (w.cols < 2 || w.rows < 2) {
    throw InputError(
        fmt::format("{}: a raster needs at least 2 x 2 posts (window is {} x {})", path, w.cols, w.rows));
  }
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
  int has_nodata = 0;
  double nodata = band.GetNoDataValue(&has_nodata);
  if (in.nodata) {
    has_nodata = 1;
    nodata = *in.nodata;
  }
  const bool nodata_nan = has_nodata && std::isnan(nodata);
  const bool fail = on_bad_sample == "fail";

  TerrainSamples s;
  s.grid_cols = w.cols;
  s.grid_rows = w.rows;
  s.post_index.assign(n, kNone);
  s.points.reserve(n - std::count_if(z.begin(), z.end(), [&](double v) {
                     return has_nodata && (v == nodata || (nodata_nan && std::isnan(v)));
                   }));
  for (int r = 0; r < w.rows; ++r) {
    for (int c = 0; c < w.cols; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * w.cols + c;
      const double v = z[k];
      if (has_nodata && (v == nodata || (nodata_nan && std::isnan(v)))) {
        ++s.nodata_skipped;
        continue;
      }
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

  // Domain: the rectangle through the outer post centres, one vertex per edge post,
  // so that the reprojected outline follows the posts exactly.
  std::vector<double> dx, dy;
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
  s.domain.resize(dx.size());
  for (std::size_t i = 0; i < dx.size(); ++i) s.domain[i] = {dx[i], dy[i]};
  if (signed_area2(s.domain) < 0) std::reverse(s.domain.begin(), s.domain.end());
  return s;
}

}  // namespace tnm::io_detail
