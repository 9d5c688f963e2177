#include "geo/ecef.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/synthetic.hpp"

namespace tnm {
namespace {

constexpr double kA = 6378137.0;          // WGS84 semi-major axis
constexpr double kF = 1 / 298.257223563;  // WGS84 flattening
constexpr double kB = kA * (1 - kF);      // semi-minor axis

double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

TEST(Ecef, AxesOfTheEllipsoid) {
  const Vec3 o = ecef_from_geodetic(0, 0, 0);
  EXPECT_NEAR(o.x, kA, 1e-6);
  EXPECT_NEAR(o.y, 0, 1e-6);
  EXPECT_NEAR(o.z, 0, 1e-6);
  const Vec3 e = ecef_from_geodetic(90, 0, 100);
  EXPECT_NEAR(e.x, 0, 1e-6);
  EXPECT_NEAR(e.y, kA + 100, 1e-6);
  const Vec3 n = ecef_from_geodetic(12, 90, -50);
  EXPECT_NEAR(n.z, kB - 50, 1e-6);
  EXPECT_NEAR(std::hypot(n.x, n.y), 0, 1e-6);
}

// The closed form of geodetic -> ECEF, against GeographicLib, and the way back.
TEST(Ecef, MatchesTheClosedFormAndRoundTrips) {
  test::Rng rng(7);
  const double e2 = kF * (2 - kF);
  for (int i = 0; i < 200; ++i) {
    const double lon = rng.uniform(-180, 180), lat = rng.uniform(-89.9, 89.9), h = rng.uniform(-500, 9000);
    const double phi = lat * M_PI / 180, lam = lon * M_PI / 180;
    const double nu = kA / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
    const Vec3 p = ecef_from_geodetic(lon, lat, h);
    EXPECT_NEAR(p.x, (nu + h) * std::cos(phi) * std::cos(lam), 1e-6);
    EXPECT_NEAR(p.y, (nu + h) * std::cos(phi) * std::sin(lam), 1e-6);
    EXPECT_NEAR(p.z, (nu * (1 - e2) + h) * std::sin(phi), 1e-6);
    const Vec3 g = geodetic_from_ecef(p);
    EXPECT_NEAR(g.x, lon, 1e-9);
    EXPECT_NEAR(g.y, lat, 1e-9);
    EXPECT_NEAR(g.z, h, 1e-6);
  }
}

// East, north, up are orthonormal and right-handed; up is the ellipsoid normal (a
// point 1 m up is 1 m higher), east points to growing longitude.
TEST(Ecef, EnuFrameIsOrthonormalWithUpAlongTheNormal) {
  test::Rng rng(11);
  for (int i = 0; i < 100; ++i) {
    const double lon = rng.uniform(-180, 180), lat = rng.uniform(-89, 89), h = rng.uniform(0, 4000);
    const EnuFrame f = enu_frame(lon, lat, h);
    EXPECT_NEAR(dot(f.east, f.east), 1, 1e-12);
    EXPECT_NEAR(dot(f.north, f.north), 1, 1e-12);
    EXPECT_NEAR(dot(f.up, f.up), 1, 1e-12);
    EXPECT_NEAR(dot(f.east, f.north), 0, 1e-12);
    EXPECT_NEAR(dot(f.east, f.up), 0, 1e-12);
    const Vec3 c = {f.east.y * f.north.z - f.east.z * f.north.y, f.east.z * f.north.x - f.east.x * f.north.z,
                    f.east.x * f.north.y - f.east.y * f.north.x};
    EXPECT_NEAR(dot(c, f.up), 1, 1e-12);  // east x north = up
    const Vec3 o = ecef_from_geodetic(lon, lat, h);
    EXPECT_NEAR(f.origin.x, o.x, 1e-9);
    const Vec3 up1 = ecef_from_geodetic(lon, lat, h + 1);
    EXPECT_NEAR(dot({up1.x - o.x, up1.y - o.y, up1.z - o.z}, f.up), 1, 1e-6);
    const Vec3 east = ecef_from_geodetic(lon + 1e-6, lat, h);
    EXPECT_GT(dot({east.x - o.x, east.y - o.y, east.z - o.z}, f.east), 0);
  }
}

}  // namespace
}  // namespace tnm
