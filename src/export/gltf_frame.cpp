#include "export/gltf_frame.hpp"

#include <vector>

#include "core/error.hpp"
#include "geo/ecef.hpp"
#include "io/crs.hpp"

namespace tnm {

GltfFrame::GltfFrame(Kind k) : kind_(k) {}
GltfFrame::GltfFrame(GltfFrame&&) noexcept = default;
GltfFrame& GltfFrame::operator=(GltfFrame&&) noexcept = default;
GltfFrame::~GltfFrame() = default;

GltfFrame GltfFrame::local() { return GltfFrame(Kind::local); }

GltfFrame GltfFrame::ecef(const std::string& crs_wkt, const std::string& what) {
  if (crs_wkt.empty())
    throw InputError(what + ": the store has no CRS, so it cannot be placed on the globe (use --local)");
  GltfFrame f(Kind::ecef);
  // Transform throws InputError for a local engineering CRS; say what to do instead.
  try {
    f.to_lonlat_ = std::make_unique<Transform>(crs_wkt, resolve_crs("EPSG:4326", "glTF frame"), what);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (an ECEF glTF needs geographic coordinates; use --local)");
  }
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
