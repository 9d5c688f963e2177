// write_geotiff: a level's surface re-rasterized with its own exact triangle
// interpolation, written strip by strip through GDAL's GTiff driver.
//
// Coverage rule: a pixel centre c belongs to triangle t when every edge function of t
// is >= 0 at c. Each edge function is evaluated from the edge's endpoints in
// lexicographic order (sign flipped for the triangle that runs the edge the other way),
// so the two triangles of an edge compute the same value at every centre: a centre is
// in exactly one of them, or on the edge and in both. No pixel inside the mesh is
// missed and none outside is written.
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "core/error.hpp"
#include "core/log.hpp"
#include "export/extract_writers.hpp"

namespace tnm {
namespace {

constexpr float kNodata = -9999.0f;

bool lex_less(const Vec3& a, const Vec3& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; }

struct Edge {
  Vec3 a, b;  // lexicographic order
  double sign;
  double at(double x, double y) const { return sign * ((b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x)); }
};
Edge make_edge(const Vec3& p, const Vec3& q) { return lex_less(p, q) ? Edge{p, q, 1.0} : Edge{q, p, -1.0}; }

class GeoTiffFile {
 public:
  GeoTiffFile(const std::filesystem::path& out, int width, int height, const double gt[6],
              const std::string& wkt)
      : out_(out), tmp_(out.string() + ".tmp." + std::to_string(::getpid()) + ".tif") {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!drv) throw RuntimeError(out_.string() + ": GDAL has no GTiff driver");
    const bool tiled = width > 512 || height > 512;
    CPLStringList opts;
    opts.SetNameValue("COMPRESS", "DEFLATE");
    opts.SetNameValue("PREDICTOR", "3");
    opts.SetNameValue("BIGTIFF", "IF_SAFER");
    if (tiled) {
      opts.SetNameValue("TILED", "YES");
      opts.SetNameValue("BLOCKXSIZE", "256");
      opts.SetNameValue("BLOCKYSIZE", "256");
    }
    std::remove(tmp_.c_str());
    CPLErrorReset();
    ds_ = drv->Create(tmp_.c_str(), width, height, 1, GDT_Float32, opts.List());
    if (!ds_) fail("cannot create " + tmp_);
    if (ds_->SetGeoTransform(const_cast<double*>(gt)) != CE_None) fail("cannot set the geotransform");
    if (!wkt.empty()) {
      OGRSpatialReference srs;
      if (srs.importFromWkt(wkt.c_str()) != OGRERR_NONE) fail("cannot parse the CRS");
      srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      if (ds_->SetSpatialRef(&srs) != CE_None) fail("cannot set the CRS");
    } else {
      spdlog::warn("export {}: the surface has no CRS; the GeoTIFF has none", out_.string());
    }
    band_ = ds_->GetRasterBand(1);
    band_->SetNoDataValue(kNodata);
  }
  ~GeoTiffFile() {
    if (ds_) GDALClose(ds_);
    if (!committed_) std::remove(tmp_.c_str());
  }
  void write_rows(int row0, int rows, int width, float* data) {
    if (band_->RasterIO(GF_Write, 0, row0, width, rows, data, width, rows, GDT_Float32, 0, 0, nullptr) !=
        CE_None)
      fail("cannot write rows " + std::to_string(row0) + ".." + std::to_string(row0 + rows - 1));
  }
  void commit() {
    CPLErrorReset();
    GDALDataset* ds = ds_;
    ds_ = nullptr;
    GDALClose(ds);
    if (CPLGetLastErrorType() == CE_Failure) fail("cannot finish " + tmp_);
    std::error_code ec;
    std::filesystem::rename(tmp_, out_, ec);
    if (ec) fail("cannot rename " + tmp_ + " (" + ec.message() + ")");
    committed_ = true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const std::string gdal = CPLGetLastErrorMsg();
    throw RuntimeError(out_.string() + ": " + what + (gdal.empty() ? "" : " (" + gdal + ")"));
  }
  std::filesystem::path out_;
  std::string tmp_;
  GDALDataset* ds_ = nullptr;
  GDALRasterBand* band_ = nullptr;
  bool committed_ = false;
};

}  // namespace

void write_geotiff(const LevelExtract& x, const GeoTiffOptions& opt, const std::filesystem::path& out) {
  const double R = opt.resolution;
  if (!(R > 0) || !std::isfinite(R))
    throw ConfigError("export geotiff: --resolution must be a positive number of CRS units per pixel");
  if (opt.strip_rows <= 0 || opt.strip_rows % 256 != 0)
    throw ConfigError("export geotiff: strip_rows must be a positive multiple of 256");
  const LevelSurface& s = x.surface;
  if (s.triangles.empty()) throw ConfigError("export geotiff: the surface is empty");
  Box2 bb;
  for (const auto& t : s.triangles)
    for (std::uint32_t v : t) bb.expand(s.vertices[v].x, s.vertices[v].y);
  // Grid aligned to multiples of R, covering the bounds.
  const double gx0 = std::floor(bb.min_x / R) * R, gy1 = std::ceil(bb.max_y / R) * R;
  double gx1 = std::ceil(bb.max_x / R) * R, gy0 = std::floor(bb.min_y / R) * R;
  if (gx1 <= gx0) gx1 = gx0 + R;
  if (gy1 <= gy0) gy0 = gy1 - R;
  const double wd = std::round((gx1 - gx0) / R), hd = std::round((gy1 - gy0) / R);
  if (wd >= 2147483647.0 || hd >= 2147483647.0)
    throw ConfigError("export geotiff: " + std::to_string(wd) + " x " + std::to_string(hd) +
                      " pixels is too large; use a coarser --resolution");
  const int width = static_cast<int>(wd), height = static_cast<int>(hd);
  if (width < 4 || height < 4)
    spdlog::warn("export {}: the raster is only {} x {} pixels; --resolution is in the output CRS's units "
                 "(degrees for a geographic CRS)",
                 out.string(), width, height);
  const double gt[6] = {gx0, R, 0, gy1, 0, -R};
  GeoTiffFile file(out, width, height, gt, x.crs_wkt);

  // Pixel centres: x = gx0 + (c + 0.5) R, y = gy1 - (r + 0.5) R (the same expression for
  // every triangle, so shared-edge tests see the same numbers).
  const auto cx = [&](int c) { return gx0 + (c + 0.5) * R; };
  const auto cy = [&](int r) { return gy1 - (r + 0.5) * R; };
  const auto row_range = [&](double ymin, double ymax, int& r0, int& r1) {
    r0 = std::max(0, static_cast<int>(std::ceil((gy1 - ymax) / R - 0.5)) - 1);
    r1 = std::min(height - 1, static_cast<int>(std::floor((gy1 - ymin) / R - 0.5)) + 1);
  };
  // Triangles bucketed by the strip of their first row; a strip rasterizes its bucket
  // and the triangles of earlier buckets that reach into it.
  const int H = opt.strip_rows;
  const int strips = (height + H - 1) / H;
  std::vector<std::uint32_t> start(static_cast<std::size_t>(strips) + 1, 0);
  std::vector<int> first_row(s.triangles.size()), last_row(s.triangles.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const Vec3 &a = s.vertices[tri[0]], &b = s.vertices[tri[1]], &c = s.vertices[tri[2]];
    int r0, r1;
    row_range(std::min({a.y, b.y, c.y}), std::max({a.y, b.y, c.y}), r0, r1);
    first_row[t] = r0;
    last_row[t] = r1;
    if (r0 <= r1) ++start[static_cast<std::size_t>(r0 / H) + 1];
  }
  for (int i = 0; i < strips; ++i) start[i + 1] += start[i];
  std::vector<std::uint32_t> order(start.back());
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t t = 0; t < s.triangles.size(); ++t)
      if (first_row[t] <= last_row[t]) order[fill[first_row[t] / H]++] = t;
  }
  std::vector<std::uint32_t> active, next_active;
  std::vector<float> buf;
  for (int strip = 0; strip < strips; ++strip) {
    const int row0 = strip * H, rows = std::min(H, height - row0);
    buf.assign(static_cast<std::size_t>(rows) * width, kNodata);
    for (std::uint32_t k = start[strip]; k < start[strip + 1]; ++k) active.push_back(order[k]);
    next_active.clear();
    for (std::uint32_t t : active) {
      const auto& tri = s.triangles[t];
      const Vec3 &a = s.vertices[tri[0]], &b = s.vertices[tri[1]], &c = s.vertices[tri[2]];
      const Edge ea = make_edge(b, c), eb = make_edge(c, a), ec = make_edge(a, b);  // opposite a, b, c
      const double area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      if (!(area2 > 0)) continue;  // degenerate or clockwise: no pixels
      const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
      const int c0 = std::max(0, static_cast<int>(std::ceil((xmin - gx0) / R - 0.5)) - 1);
      const int c1 = std::min(width - 1, static_cast<int>(std::floor((xmax - gx0) / R - 0.5)) + 1);
      const int r_lo = std::max(first_row[t], row0), r_hi = std::min(last_row[t], row0 + rows - 1);
      for (int r = r_lo; r <= r_hi; ++r) {
        const double y = cy(r);
        // The triangle's x-span on this row (padded a pixel; the edge tests decide).
        double sx0 = xmax, sx1 = xmin;
        const Vec3* v[3] = {&a, &b, &c};
        for (int i = 0; i < 3; ++i) {
          const Vec3 &p = *v[i], &q = *v[(i + 1) % 3];
          if ((p.y <= y && y <= q.y) || (q.y <= y && y <= p.y)) {
            const double xi = p.y == q.y ? std::min(p.x, q.x) : p.x + (y - p.y) / (q.y - p.y) * (q.x - p.x);
            const double xj = p.y == q.y ? std::max(p.x, q.x) : xi;
            sx0 = std::min(sx0, xi);
            sx1 = std::max(sx1, xj);
          }
        }
        int k0 = c0, k1 = c1;
        if (sx0 <= sx1) {
          k0 = std::max(c0, static_cast<int>(std::ceil((sx0 - gx0) / R - 0.5)) - 1);
          k1 = std::min(c1, static_cast<int>(std::floor((sx1 - gx0) / R - 0.5)) + 1);
        }
        float* line = buf.data() + static_cast<std::size_t>(r - row0) * width;
        for (int col = k0; col <= k1; ++col) {
          const double px = cx(col);
          const double wa = ea.at(px, y), wb = eb.at(px, y), wc = ec.at(px, y);
          if (wa < 0 || wb < 0 || wc < 0) continue;
          const double sum = wa + wb + wc;
          if (!(sum > 0)) continue;
          line[col] = static_cast<float>((wa * a.z + wb * b.z + wc * c.z) / sum);
        }
      }
      if (last_row[t] >= row0 + rows) next_active.push_back(t);
    }
    active.swap(next_active);
    file.write_rows(row0, rows, width, buf.data());
  }
  file.commit();
}

}  // namespace tnm
