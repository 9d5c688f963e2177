#pragma once
// Choice of a working CRS for `crs: auto` (GeographicLib UTMUPS).
#include <string>

#include "core/geometry.hpp"

namespace tnm {

struct UtmChoice {
  int epsg = 0;            // 326zz / 327zz (UTM north/south), 32661 / 32761 (UPS)
  int zone = 0;            // 1..60, 0 for UPS
  bool north = true;
  std::string warning;     // non-empty when the domain is wider than the zone
};

// The UTM/UPS zone of the centre of a lon/lat box; warns when the box spans more
// than the zone (more than 3 degrees of longitude beyond the central meridian).
UtmChoice choose_utm_ups(const Box2& lonlat);

}  // namespace tnm
