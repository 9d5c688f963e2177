#pragma once
// GltfFrame: the coordinates a glb is written in (z up; the writer turns them into
// glTF's y-up axes).
// - ecef: the store's working CRS is transformed to WGS84 longitude/latitude with
//   GDAL/PROJ (io/crs.hpp Transform); heights are taken as orthometric (EGM96, the
//   usual meaning of a DEM's heights, within a metre or two of national geoids) and made
//   ellipsoidal by PROJ with the EGM96 grid (egm96_15.gtx, Debian's proj-data), or
//   kept as they are with Heights::ellipsoidal; then to ECEF with GeographicLib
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
  enum class Heights { orthometric, ellipsoidal };

  // Throws InputError naming `what` (e.g. the store) when the CRS has no
  // transformation to geographic coordinates (a local engineering CRS: use local()),
  // and RuntimeError when orthometric heights are asked for and PROJ has no EGM96 grid.
  static GltfFrame ecef(const std::string& crs_wkt, const std::string& what,
                        Heights heights = Heights::orthometric);
  static GltfFrame local();

  GltfFrame(GltfFrame&&) noexcept;
  GltfFrame& operator=(GltfFrame&&) noexcept;
  ~GltfFrame();

  Kind kind() const { return kind_; }
  // In place, working CRS -> frame coordinates. Throws InputError naming `what` if a
  // point cannot be transformed.
  void apply(std::span<Vec3> points, const std::string& what) const;
  Vec3 apply(Vec3 p, const std::string& what) const;
  // WGS84 longitude, latitude (degrees) and ellipsoidal height of working-CRS points,
  // in place (ecef frames only; RuntimeError otherwise).
  void to_geographic(std::span<Vec3> points, const std::string& what) const;

 private:
  explicit GltfFrame(Kind k);
  Kind kind_;
  std::unique_ptr<Transform> to_lonlat_;  // working CRS -> EPSG:4326 (ecef only)
  struct Geoid;
  std::unique_ptr<Geoid> geoid_;  // EGM96 heights -> ellipsoidal (orthometric only)
};

}  // namespace tnm
