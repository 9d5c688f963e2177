#include "geo/utm.hpp"

#include <cmath>

#include <GeographicLib/UTMUPS.hpp>
#include <fmt/format.h>

namespace tnm {

UtmChoice choose_utm_ups(const Box2& lonlat) {
  const double lon = 0.5 * (lonlat.min_x + lonlat.max_x);
  const double lat = 0.5 * (lonlat.min_y + lonlat.max_y);
  UtmChoice c;
  c.zone = GeographicLib::UTMUPS::StandardZone(lat, lon);
  c.north = lat >= 0;
  if (c.zone == GeographicLib::UTMUPS::UPS) {
    c.epsg = c.north ? 32661 : 32761;
    c.zone = 0;
    return c;
  }
  c.epsg = (c.north ? 32600 : 32700) + c.zone;
  const double central = -183.0 + 6.0 * c.zone;
  const double reach = std::max(std::abs(lonlat.min_x - central), std::abs(lonlat.max_x - central));
  if (reach > 3.0 + 1e-9) {
    const int z0 = GeographicLib::UTMUPS::StandardZone(lat, lonlat.min_x);
    const int z1 = GeographicLib::UTMUPS::StandardZone(lat, lonlat.max_x);
    // Scale error of transverse Mercator at angular distance d from the central
    // meridian: k ≈ 0.9996 (1 + (d cos φ)^2 / 2), d in radians.
    const double d = reach * M_PI / 180.0 * std::cos(lat * M_PI / 180.0);
    const double scale = 0.9996 * (1 + d * d / 2);
    c.warning = fmt::format(
        "crs: auto chose UTM zone {}{} (EPSG:{}) for the domain centre, but the domain spans "
        "longitudes {:.3f}..{:.3f} (zones {}..{}); at its edges the scale error reaches {:.2f} % "
        "— set `crs:` to a projection made for the whole area for less distortion",
        c.zone, c.north ? "N" : "S", c.epsg, lonlat.min_x, lonlat.max_x, z0, z1,
        (scale - 1) * 100);
  }
  return c;
}

}  // namespace tnm
