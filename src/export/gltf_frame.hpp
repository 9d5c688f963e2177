#pragma once
// GltfFrame: the coordinates a glb is written in (z up; the writer turns them into
// glTF's y-up axes).
// - ecef: the store's working CRS is transformed to WGS84 longitude/latitude with
//   GDAL/PROJ (io/crs.hpp Transform), heights are kept as they are and taken as
//   ellipsoidal heights (no geoid model is applied), then to ECEF with GeographicLib
//   (geo/ecef.hpp). This is what 3D Tiles clients (CesiumJS) place on the globe.
// - local: the working CRS itself (x east, y north, z up, metres), for viewers that
//   have no globe.
#include <memory>
#include <span>
#include <string>

#include "core/geometry.hpp"

namespace tnm {

class Transform;

class GltfFrame {
 public:
  enum class Kind { ecef, local };

  // Throws InputError naming `what` (e.g. the store) when the CRS has no
  // transformation to geographic coordinates (a local engineering CRS: use local()).
  static GltfFrame ecef(const std::string& crs_wkt, const std::string& what);
  static GltfFrame local();

  GltfFrame(GltfFrame&&) noexcept;
  GltfFrame& operator=(GltfFrame&&) noexcept;
  ~GltfFrame();

  Kind kind() const { return kind_; }
  // In place, working CRS -> frame coordinates. Throws InputError naming `what` if a
  // point cannot be transformed.
  void apply(std::span<Vec3> points, const std::string& what) const;
  Vec3 apply(Vec3 p, const std::string& what) const;
  // WGS84 longitude, latitude (degrees) and height of working-CRS points, in place
  // (ecef frames only; RuntimeError otherwise).
  void to_geographic(std::span<Vec3> points, const std::string& what) const;

 private:
  explicit GltfFrame(Kind k);
  Kind kind_;
  std::unique_ptr<Transform> to_lonlat_;  // working CRS -> EPSG:4326 (ecef only)
};

}  // namespace tnm
