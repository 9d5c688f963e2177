#pragma once
// Earth-centred, earth-fixed (ECEF) coordinates on the WGS84 ellipsoid
// (GeographicLib::Geocentric::WGS84()), for the glTF and 3D Tiles exports.
#include "core/geometry.hpp"

namespace tnm {

// WGS84 geodetic longitude, latitude (degrees) and ellipsoidal height (m) -> ECEF (m).
Vec3 ecef_from_geodetic(double lon_deg, double lat_deg, double height);
// ECEF (m) -> {longitude, latitude (degrees), ellipsoidal height (m)} as {x, y, z}.
Vec3 geodetic_from_ecef(const Vec3& ecef);

// The local east-north-up frame at a geodetic point: its origin and unit axes in ECEF.
struct EnuFrame {
  Vec3 origin, east, north, up;
};
EnuFrame enu_frame(double lon_deg, double lat_deg, double height);

}  // namespace tnm
