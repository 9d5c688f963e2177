#include "geo/ecef.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <vector>

namespace tnm {

Vec3 ecef_from_geodetic(double lon_deg, double lat_deg, double height) {
  Vec3 r;
  GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, height, r.x, r.y, r.z);
  return r;
}

Vec3 geodetic_from_ecef(const Vec3& ecef) {
  Vec3 g;
  GeographicLib::Geocentric::WGS84().Reverse(ecef.x, ecef.y, ecef.z, g.y, g.x, g.z);
  return g;
}

EnuFrame enu_frame(double lon_deg, double lat_deg, double height) {
  // M rotates local ENU vectors into ECEF: its columns are the east, north, up axes.
  std::vector<double> m(9);
  EnuFrame f;
  GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, height, f.origin.x, f.origin.y, f.origin.z, m);
  f.east = {m[0], m[3], m[6]};
  f.north = {m[1], m[4], m[7]};
  f.up = {m[2], m[5], m[8]};
  return f;
}

}  // namespace tnm
