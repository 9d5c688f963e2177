#pragma once
// CRS handling through GDAL/OGR (OGRSpatialReference, PROJ underneath). Axis order is
// always traditional GIS order (x = easting / longitude, y = northing / latitude).
#include <memory>
#include <span>
#include <string>

#include "core/geometry.hpp"

namespace tnm {

// Resolves "EPSG:n", WKT, PROJ strings or anything SetFromUserInput accepts to WKT2.
// Throws ConfigError naming `what` (e.g. "crs") when it cannot be resolved.
std::string resolve_crs(const std::string& spec, const std::string& what);

// True when wkt is a geographic (lon/lat) CRS.
bool is_geographic(const std::string& wkt);
// True when wkt is a local/engineering CRS (no datum; cannot be transformed).
bool is_local(const std::string& wkt);
// Short human name of a CRS ("WGS 84 / UTM zone 13N (EPSG:32613)").
std::string crs_name(const std::string& wkt);
// Whether two CRS definitions are the same CRS.
bool same_crs(const std::string& a, const std::string& b);

// Point transformation between two CRS (identity when they are the same). A local
// (engineering) CRS can only be "transformed" to itself: anything else throws
// InputError naming `what` (e.g. the file being read).
class Transform {
 public:
  Transform(const std::string& src_wkt, const std::string& dst_wkt, const std::string& what = "");
  ~Transform();
  Transform(Transform&&) noexcept;
  Transform& operator=(Transform&&) noexcept;
  bool identity() const { return impl_ == nullptr; }
  // In place; throws InputError naming `what` if any point fails to transform.
  void apply(std::span<double> x, std::span<double> y, const std::string& what) const;
  Vec2 apply(Vec2 p, const std::string& what) const;
  // In place, never throws for a point: ok[i] = 0 where point i fails (its x, y are
  // then NaN). Same OGR call as apply(), so the points that succeed are bit-identical
  // to apply()'s. Returns the number of failures.
  std::size_t try_apply(std::span<double> x, std::span<double> y, std::span<char> ok) const;
  // Bounding box of the transformed box, its edges densified (GDAL TransformBounds,
  // 21 points per edge). Throws InputError naming `what` on failure.
  Box2 apply_bounds(const Box2& box, const std::string& what) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tnm
