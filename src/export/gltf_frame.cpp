#include "export/gltf_frame.hpp"

#include <ogr_spatialref.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "geo/ecef.hpp"
#include "io/crs.hpp"

namespace tnm {

// EGM96 orthometric height -> WGS84 ellipsoidal height at a longitude/latitude, by PROJ
// (EPSG:4326+5773 -> EPSG:4979, the egm96_15.gtx grid).
struct GltfFrame::Geoid {
  std::unique_ptr<OGRCoordinateTransformation> ct;

  Geoid() {
    OGRSpatialReference src, dst;
    src.SetFromUserInput("EPSG:4326+5773");
    dst.importFromEPSG(4979);
    src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    dst.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRCoordinateTransformationOptions opt;
    opt.SetBallparkAllowed(false);  // a missing grid must fail, not pass heights through
    ct.reset(OGRCreateCoordinateTransformation(&src, &dst, opt));
    // EGM96 puts the geoid 17.16 m above the ellipsoid at (0, 0).
    double x = 0, y = 0, z = 0;
    if (!ct || !ct->Transform(1, &x, &y, &z) || !(std::abs(z - 17.16) < 0.5))
      throw RuntimeError(
          "glTF frame: PROJ cannot convert EGM96 heights to ellipsoidal heights (is the proj-data grid "
          "egm96_15.gtx installed?); export with --ellipsoidal-heights to place the heights as they are");
  }
  // z += geoid undulation at (x, y) = (lon, lat), in place.
  void apply(std::vector<double>& x, std::vector<double>& y, std::span<Vec3> pts, const std::string& what) {
    std::vector<double> z(x.size(), 0.0);
    std::vector<int> ok(x.size(), 0);
    std::vector<double> lon = x, lat = y;
    ct->Transform(static_cast<int>(x.size()), lon.data(), lat.data(), z.data(), ok.data());
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!ok[i] || !std::isfinite(z[i]))
        throw InputError(what + ": no EGM96 geoid height at longitude " + std::to_string(x[i]) +
                         ", latitude " + std::to_string(y[i]));
      pts[i].z += z[i];
    }
  }
};

GltfFrame::GltfFrame(Kind k) : kind_(k) {}
GltfFrame::GltfFrame(GltfFrame&&) noexcept = default;
GltfFrame& GltfFrame::operator=(GltfFrame&&) noexcept = default;
GltfFrame::~GltfFrame() = default;

GltfFrame GltfFrame::local() { return GltfFrame(Kind::local); }

GltfFrame GltfFrame::ecef(const std::string& crs_wkt, const std::string& what, Heights heights) {
  if (crs_wkt.empty())
    throw InputError(what + ": the store has no CRS, so it cannot be placed on the globe (use --local)");
  GltfFrame f(Kind::ecef);
  // Transform throws InputError for a local engineering CRS; say what to do instead.
  try {
    f.to_lonlat_ = std::make_unique<Transform>(crs_wkt, resolve_crs("EPSG:4326", "glTF frame"), what);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (an ECEF glTF needs geographic coordinates; use --local)");
  }
  if (heights == Heights::orthometric) f.geoid_ = std::make_unique<Geoid>();
  return f;
}

void GltfFrame::to_geographic(std::span<Vec3> pts, const std::string& what) const {
  if (kind_ != Kind::ecef) throw RuntimeError("GltfFrame::to_geographic on a local frame");
  // OGR transforms x and y arrays; z (the height) is not touched.
  constexpr std::size_t kChunk = 1 << 16;
  std::vector<double> x, y;
  for (std::size_t start = 0; start < pts.size(); start += kChunk) {
    const std::size_t n = std::min(kChunk, pts.size() - start);
    x.resize(n);
    y.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = pts[start + i].x;
      y[i] = pts[start + i].y;
    }
    to_lonlat_->apply(x, y, what);
    if (geoid_) geoid_->apply(x, y, pts.subspan(start, n), what);
    for (std::size_t i = 0; i < n; ++i) {
      pts[start + i].x = x[i];
      pts[start + i].y = y[i];
    }
  }
}

void GltfFrame::apply(std::span<Vec3> pts, const std::string& what) const {
  if (kind_ == Kind::local) return;
  to_geographic(pts, what);
  for (Vec3& p : pts) p = ecef_from_geodetic(p.x, p.y, p.z);
}

Vec3 GltfFrame::apply(Vec3 p, const std::string& what) const {
  apply(std::span<Vec3>(&p, 1), what);
  return p;
}

}  // namespace tnm
