#include "io/crs.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "gdal_fixtures.hpp"
#include "io/readers.hpp"

namespace tnm {
namespace {

using testing::HasSubstr;

TEST(ResolveCrs, EpsgWktAndProjStrings) {
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  EXPECT_THAT(utm, HasSubstr("PROJCRS[\"WGS 84 / UTM zone 13N\""));
  EXPECT_THAT(utm, HasSubstr("ID[\"EPSG\",32613]"));
  EXPECT_EQ(crs_name(utm), "WGS 84 / UTM zone 13N (EPSG:32613)");
  // WKT (round trip) and PROJ strings resolve to the same CRS.
  EXPECT_TRUE(same_crs(resolve_crs(utm, "crs"), utm));
  const std::string proj = resolve_crs("+proj=utm +zone=13 +datum=WGS84 +units=m +no_defs", "crs");
  EXPECT_TRUE(same_crs(proj, utm));
  EXPECT_FALSE(same_crs(utm, resolve_crs("EPSG:32614", "crs")));
}

TEST(ResolveCrs, UnknownSpecIsAConfigErrorNamingTheKey) {
  try {
    resolve_crs("EPSG:99999999", "networks[rivers].crs");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("networks[rivers].crs: cannot resolve CRS 'EPSG:99999999'"));
    EXPECT_THAT(e.what(), HasSubstr("expected EPSG:n, WKT or a PROJ string"));
  }
  EXPECT_THROW(resolve_crs("", "crs"), ConfigError);
  EXPECT_THROW(resolve_crs("not a crs at all", "crs"), ConfigError);
}

TEST(CrsKinds, GeographicProjectedLocal) {
  const std::string wgs84 = resolve_crs("EPSG:4326", "crs");
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  EXPECT_TRUE(is_geographic(wgs84));
  EXPECT_FALSE(is_geographic(utm));
  EXPECT_FALSE(is_local(wgs84));
  EXPECT_FALSE(is_local(utm));
  // The shared volcano DEM and LiDAR set carry a local engineering CRS (ENGCRS).
  const TerrainInfo volcano = inspect_terrain(test::terrain(test::shared("volcano_dem.tif")), {});
  EXPECT_TRUE(is_local(volcano.crs_wkt));
  EXPECT_FALSE(is_geographic(volcano.crs_wkt));
  EXPECT_THAT(crs_name(volcano.crs_wkt), HasSubstr("Maunga Whau"));
  const TerrainInfo lidar = inspect_terrain(test::terrain(test::shared("cgal_b9_lidar.gpkg"), "points"), {});
  EXPECT_TRUE(is_local(lidar.crs_wkt));
  EXPECT_FALSE(same_crs(volcano.crs_wkt, lidar.crs_wkt));
}

TEST(Transform, IdentityForTheSameCrs) {
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  EXPECT_TRUE(Transform(utm, utm).identity());
  EXPECT_TRUE(Transform(utm, resolve_crs("EPSG:32613", "x")).identity());
  EXPECT_FALSE(Transform(utm, resolve_crs("EPSG:4326", "x")).identity());
}

TEST(Transform, LonLatToUtmInGisOrder) {
  const Transform t(resolve_crs("EPSG:4326", "crs"), resolve_crs("EPSG:32613", "crs"));
  // On the central meridian of zone 13 (105 W): easting 500 km exactly.
  const Vec2 eq = t.apply(Vec2{-105.0, 0.0}, "test");
  EXPECT_NEAR(eq.x, 500000.0, 1e-6);
  EXPECT_NEAR(eq.y, 0.0, 1e-6);
  const Vec2 p = t.apply(Vec2{-105.0, 45.0}, "test");
  EXPECT_NEAR(p.x, 500000.0, 1e-6);
  EXPECT_NEAR(p.y, 4982950.40, 0.01);  // k0 * meridian arc to 45 N (WGS 84)
  // Bulk form gives the same numbers.
  std::vector<double> x{-105.0, -104.0}, y{45.0, 44.0};
  t.apply(x, y, "test");
  EXPECT_EQ(x[0], p.x);
  EXPECT_EQ(y[0], p.y);
  EXPECT_GT(x[1], 500000.0);
  // And back.
  const Transform back(resolve_crs("EPSG:32613", "crs"), resolve_crs("EPSG:4326", "crs"));
  const Vec2 q = back.apply(p, "test");
  EXPECT_NEAR(q.x, -105.0, 1e-9);
  EXPECT_NEAR(q.y, 45.0, 1e-9);
  const Box2 b = back.apply_bounds(Box2{400000, 4800000, 600000, 5000000}, "test");
  EXPECT_LT(b.min_x, -106.2);
  EXPECT_GT(b.max_x, -103.8);
  EXPECT_GT(b.min_y, 43.3);
  EXPECT_LT(b.max_y, 45.2);
}

TEST(Transform, FailureNamesWhat) {
  const Transform t(resolve_crs("EPSG:4326", "crs"), resolve_crs("EPSG:32613", "crs"));
  std::vector<double> x{-105.0, -105.0}, y{45.0, 95.0};  // 95 N does not exist
  try {
    t.apply(x, y, "dem.tif");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dem.tif: cannot transform point (-105, 95)"));
  }
}

TEST(Transform, LocalCrsOnlyToItself) {
  const TerrainInfo volcano = inspect_terrain(test::terrain(test::shared("volcano_dem.tif")), {});
  EXPECT_TRUE(Transform(volcano.crs_wkt, volcano.crs_wkt, "volcano").identity());
  try {
    Transform(volcano.crs_wkt, resolve_crs("EPSG:32613", "crs"), "volcano_dem.tif");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("volcano_dem.tif"));
    EXPECT_THAT(e.what(), HasSubstr("local engineering CRS"));
    EXPECT_THAT(e.what(), HasSubstr("set crs: to the same CRS"));
  }
  EXPECT_THROW(Transform(resolve_crs("EPSG:32613", "crs"), volcano.crs_wkt, "x"), InputError);
}

}  // namespace
}  // namespace tnm
