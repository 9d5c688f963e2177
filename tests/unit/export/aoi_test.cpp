// Aoi: parsing, cleaning, convex decomposition (pieces tile the polygon exactly), the
// point test, and reading polygon files in another CRS.
#include "export/aoi.hpp"

#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <fstream>

#include "clip_test_util.hpp"
#include "core/error.hpp"
#include "export_test_util.hpp"
#include "io/crs.hpp"
#include "model/predicates.hpp"
#include "support/synthetic.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;

TEST(Aoi, ParsesABoxAndRefusesAnythingElse) {
  const Aoi a = parse_aoi_box("1, 2,3.5 ,4e1");
  EXPECT_TRUE(a.is_box());
  EXPECT_EQ(a.bounds(), (Box2{1, 2, 3.5, 40}));
  EXPECT_EQ(a.pieces().size(), 1u);
  EXPECT_DOUBLE_EQ(a.area(), 2.5 * 38);
  for (const char* bad : {"", "1,2,3", "1,2,3,4,5", "1,2,x,4", "3,2,1,4", "1,2,3,2", "1,,3,4", "nan,2,3,4"})
    EXPECT_THAT(test::error_of<ConfigError>([&] { parse_aoi_box(bad); }), HasSubstr("--aoi")) << bad;
}

// A box in lon/lat is the curved polygon it covers in UTM: the points just inside each
// edge (in lon/lat) are in it, those just outside are not, even midway along the edges
// where the projected edge bends away from the chord between the corners.
TEST(Aoi, BoxInAnotherCrsIsThePolygonItCovers) {
  const std::string utm = resolve_crs("EPSG:32613", "test");
  const Box2 ll{-107.25, 43.1, -105.4, 44.05};
  const Aoi a = aoi_box_in_crs(ll, "EPSG:4326", utm);
  EXPECT_FALSE(a.is_box());
  EXPECT_EQ(a.parts().size(), 1u);
  const Transform to_utm(resolve_crs("EPSG:4326", "test"), utm);
  int checked = 0;
  for (int i = 1; i < 20; ++i) {  // along the edges, not at the corners (on two edges)
    const double t = i / 20.0, x = ll.min_x + t * ll.width(), y = ll.min_y + t * ll.height();
    const double d = 1e-4;  // about 10 m
    for (const auto& [in, out] : {std::pair{Vec2{x, ll.min_y + d}, Vec2{x, ll.min_y - d}},
                                  std::pair{Vec2{x, ll.max_y - d}, Vec2{x, ll.max_y + d}},
                                  std::pair{Vec2{ll.min_x + d, y}, Vec2{ll.min_x - d, y}},
                                  std::pair{Vec2{ll.max_x - d, y}, Vec2{ll.max_x + d, y}}}) {
      EXPECT_TRUE(a.contains(to_utm.apply(in, "test"))) << in.x << ", " << in.y;
      EXPECT_FALSE(a.contains(to_utm.apply(out, "test"))) << out.x << ", " << out.y;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 76);
  // Its area is the box's on the ground: 1.85 x 0.95 degrees near 43.6 N.
  EXPECT_NEAR(a.area() / 1e6, 1.85 * 111.32 * std::cos(43.575 * M_PI / 180) * 0.95 * 111.13,
              0.01 * a.area() / 1e6);
  // In the store's own CRS it is the box itself; a CRS that does not resolve is refused.
  EXPECT_TRUE(aoi_box_in_crs({1, 2, 3, 4}, "EPSG:32613", utm).is_box());
  EXPECT_THROW(aoi_box_in_crs(ll, "EPSG:999999", utm), ConfigError);
  EXPECT_THROW(aoi_box_in_crs({3, 2, 1, 4}, "EPSG:4326", utm), ConfigError);
}

TEST(Aoi, CleansRingsAndRefusesInvalidPolygons) {
  // Clockwise, closed, with a repeated point and a straight-angle vertex: a square.
  const Aoi a = Aoi::polygon({{{0, 0}, {0, 10}, {0, 10}, {10, 10}, {10, 5}, {10, 0}, {0, 0}}});
  EXPECT_EQ(a.parts()[0].size(), 4u);
  EXPECT_TRUE(a.is_box());
  EXPECT_GT(test::ring_area(a.parts()[0]), 0);  // counter-clockwise
  EXPECT_THAT(test::error_of<InputError>([] {
                Aoi::polygon({{{0, 0}, {1, 1}, {2, 2}}});
              }),
              HasSubstr("fewer than 3"));
  EXPECT_THAT(test::error_of<InputError>([] {
                Aoi::polygon({{{0, 0}, {10, 10}, {10, 0}, {0, 10}}});
              }),
              HasSubstr("not a valid polygon"));
  EXPECT_THAT(test::error_of<InputError>([] {
                Aoi::polygon({{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {{5, 5}, {15, 5}, {15, 15}, {5, 15}}});
              }),
              HasSubstr("not a valid polygon"));
}

TEST(Aoi, ConvexPiecesTileRandomPolygonsExactly) {
  test::Rng rng(11);
  for (int iter = 0; iter < 200; ++iter) {
    // Star-shaped, up to 60 corners.
    const int k = 5 + static_cast<int>(rng.next() % 56);
    std::vector<double> ang;
    for (int i = 0; i < k; ++i) ang.push_back(rng.uniform(0, 2 * M_PI));
    std::sort(ang.begin(), ang.end());
    std::vector<Vec2> ring;
    for (double t : ang) {
      const double r = rng.uniform(10, 100);
      ring.push_back({700000 + r * std::cos(t), 5300000 + r * std::sin(t)});
    }
    std::optional<Aoi> a;
    try {
      a = Aoi::polygon({ring});
    } catch (const InputError&) {
      continue;
    }
    double sum = 0;
    for (const AoiPiece& p : a->pieces()) {
      const std::size_t n = p.ring.size();
      for (std::size_t i = 0; i < n; ++i)
        EXPECT_GT(orient2d(p.ring[i], p.ring[(i + 1) % n], p.ring[(i + 2) % n]), 0);
      sum += test::ring_area(p.ring);
      EXPECT_EQ(p.outline.size(), n);
    }
    EXPECT_NEAR(sum, a->area(), 1e-9 * a->area());
    // Hertel-Mehlhorn: at most 4x the minimum, which is >= the reflex corners / 2 + 1.
    std::size_t reflex = 0;
    const auto& r = a->parts()[0];
    for (std::size_t i = 0; i < r.size(); ++i)
      reflex += orient2d(r[(i + r.size() - 1) % r.size()], r[i], r[(i + 1) % r.size()]) < 0;
    EXPECT_LE(a->pieces().size(), std::max<std::size_t>(1, 2 * reflex + 2));
    // contains() agrees with an even-odd test away from the outline.
    for (int s = 0; s < 50; ++s) {
      const Vec2 p{rng.uniform(699890, 700110), rng.uniform(5299890, 5300110)};
      if (test::ring_distance(p, r) < 1e-6) continue;
      EXPECT_EQ(a->contains(p), test::in_ring(p, r));
    }
  }
}

class AoiFile : public test::ExportDir {};

TEST_F(AoiFile, ReadsAndUnionsPolygonsReprojectedToTheStoreCrs) {
  // Two overlapping lon/lat squares near 15 E 47 N, written as GeoJSON (EPSG:4326).
  const auto path = dir_ / "aoi.geojson";
  std::ofstream(path) << R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[15.0,47.0],[15.01,47.0],[15.01,47.01],[15.0,47.01],[15.0,47.0]]]}},
    {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[15.005,47.005],[15.02,47.005],[15.02,47.02],[15.005,47.02],[15.005,47.005]]]}},
    {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[15,47],[16,48]]}}]})";
  const std::string utm = resolve_crs("EPSG:32633", "test");
  const Aoi a = read_aoi_file(path, utm);
  ASSERT_EQ(a.parts().size(), 1u);   // unioned
  EXPECT_GT(a.pieces().size(), 1u);  // an L-ish octagon: not convex
  const Transform tr(resolve_crs("EPSG:4326", "test"), utm, "test");
  const Vec2 c = tr.apply({15.002, 47.002}, "test");
  EXPECT_TRUE(a.contains(c));
  EXPECT_FALSE(a.contains(tr.apply({15.015, 47.001}, "test")));
  EXPECT_GT(a.bounds().min_x, 400000);  // metres, not degrees
  // Errors name the file.
  std::ofstream(dir_ / "lines.geojson")
      << R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[15,47],[16,48]]}}]})";
  EXPECT_THAT(test::error_of<InputError>([&] { read_aoi_file(dir_ / "lines.geojson", utm); }),
              HasSubstr("lines.geojson: no polygon"));
  std::ofstream(dir_ / "hole.geojson")
      << R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[15,47],[15.1,47],[15.1,47.1],[15,47.1],[15,47]],[[15.02,47.02],[15.02,47.05],[15.05,47.05],[15.05,47.02],[15.02,47.02]]]}}]})";
  EXPECT_THAT(test::error_of<InputError>([&] { read_aoi_file(dir_ / "hole.geojson", utm); }),
              HasSubstr("holes"));
  EXPECT_THAT(test::error_of<InputError>([&] { read_aoi_file(dir_ / "missing.gpkg", utm); }),
              HasSubstr("missing.gpkg"));
}

}  // namespace
}  // namespace tnm
