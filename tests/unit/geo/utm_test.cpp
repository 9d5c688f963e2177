#include "geo/utm.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tnm {
namespace {

Box2 around(double lon, double lat, double half = 0.5) {
  return {lon - half, lat - half, lon + half, lat + half};
}

TEST(ChooseUtmUps, ZoneOfKnownCentres) {
  struct Case {
    double lon, lat;
    int zone;
    bool north;
    int epsg;
  };
  for (const Case& c : {Case{-105.0, 43.0, 13, true, 32613},     // Wyoming
                        Case{9.2, 45.5, 32, true, 32632},        // Milan
                        Case{151.2, -33.9, 56, false, 32756},    // Sydney
                        Case{-1.5, 52.5, 30, true, 32630},       // Birmingham
                        Case{174.76, -36.88, 60, false, 32760},  // Auckland
                        Case{-179.5, 10.0, 1, true, 32601}}) {
    const UtmChoice u = choose_utm_ups(around(c.lon, c.lat));
    EXPECT_EQ(u.zone, c.zone) << c.lon << ", " << c.lat;
    EXPECT_EQ(u.north, c.north) << c.lon << ", " << c.lat;
    EXPECT_EQ(u.epsg, c.epsg) << c.lon << ", " << c.lat;
    EXPECT_TRUE(u.warning.empty()) << u.warning;
  }
}

TEST(ChooseUtmUps, NorwayAndSvalbardExceptions) {
  // Standard zones widen 32V over western Norway and shift around Svalbard.
  EXPECT_EQ(choose_utm_ups(around(5.0, 60.0, 0.2)).zone, 32);
  EXPECT_EQ(choose_utm_ups(around(5.0, 50.0, 0.2)).zone, 31);
  EXPECT_EQ(choose_utm_ups(around(15.0, 78.0, 0.2)).zone, 33);
}

TEST(ChooseUtmUps, UpsNearThePoles) {
  const UtmChoice n = choose_utm_ups(around(20.0, 86.0));
  EXPECT_EQ(n.epsg, 32661);
  EXPECT_EQ(n.zone, 0);
  EXPECT_TRUE(n.north);
  const UtmChoice s = choose_utm_ups(around(-60.0, -85.0));
  EXPECT_EQ(s.epsg, 32761);
  EXPECT_EQ(s.zone, 0);
  EXPECT_FALSE(s.north);
  // Just inside the UTM band on either side.
  EXPECT_EQ(choose_utm_ups(around(-105.0, 83.0, 0.4)).epsg, 32613);
  EXPECT_EQ(choose_utm_ups(around(-105.0, -79.0, 0.4)).epsg, 32713);
}

TEST(ChooseUtmUps, WarnsForADomainWiderThanItsZone) {
  const UtmChoice u = choose_utm_ups(Box2{-111.0, 41.5, -99.0, 45.0});
  EXPECT_EQ(u.epsg, 32613);
  EXPECT_THAT(u.warning, testing::HasSubstr("zones 12..14"));
  EXPECT_THAT(u.warning, testing::HasSubstr("-111.000..-99.000"));
  EXPECT_THAT(u.warning, testing::HasSubstr("EPSG:32613"));
}

TEST(ChooseUtmUps, NoWarningWithinTheZone) {
  // Zone 13 spans -108..-102; a domain exactly that wide stays within it.
  EXPECT_TRUE(choose_utm_ups(Box2{-108.0, 40.0, -102.0, 41.0}).warning.empty());
  EXPECT_FALSE(choose_utm_ups(Box2{-108.5, 40.0, -102.0, 41.0}).warning.empty());
}

}  // namespace
}  // namespace tnm
