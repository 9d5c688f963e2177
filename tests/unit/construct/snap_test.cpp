// Snap: terrain samples closer than `snap` to a network are dropped, farther ones kept,
// tile corners never dropped.
#include "construct/snap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "construct/orient.hpp"
#include "construct_fixtures.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;

double distance_to(const std::vector<Vec3>& line, Vec2 p) {
  double d2 = 1e300;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) d2 = std::min(d2, distance2_point_segment(p, line[i].xy(), line[i + 1].xy()));
  return std::sqrt(d2);
}

TEST(Snap, DropsSamplesWithinSnapAndKeepsTheOthers) {
  const test::Grid g = test::fractal_grid(41, 41, 10.0, 2);
  const TerrainSamples t = test::grid_terrain(g);
  const std::vector<Vec3> road = {{12.3, 57.1, 5}, {143.7, 181.9, 5}, {351.2, 96.4, 5}, {388.8, 333.3, 5}};
  for (const double snap : {0.5, 3.0, 7.5}) {
    RulesSection rules = test::plain_rules();
    rules.snap = snap;
    const TNModel m = build_finest_level(t, {make_network("roads", NetworkClass::road, {road})}, rules, "WKT");
    ASSERT_EQ(test::model_problems(m), "");
    std::size_t expected = 0;
    for (const Vec3& p : t.points) expected += distance_to(road, p.xy()) < snap;
    EXPECT_EQ(m.report.samples_snapped, expected) << snap;
    std::size_t kept = 0;
    for (VertexId v = 0; v < m.points.size(); ++v)
      if (m.points.flags(v) & kPointTerrain) {
        EXPECT_GE(distance_to(road, m.points[v].xy()), snap);
        ++kept;
      }
    EXPECT_EQ(kept, t.points.size() - expected) << snap;
    if (snap > 5) {
      EXPECT_GT(expected, 20u);
    }
  }
}

// Random seed 350's geometry: a 10 m grid, a river piece from a rounded cut point to a
// grid corner passing the post (655, 585) off its line by a rounding only, and a road
// crossing the river 32 m from the corner (bridged). post_fixed: that post is a fixed
// point (a tile border point, which snapping never drops).
TNModel seed350_model(bool post_fixed) {
  test::Grid g;
  g.cols = 32, g.rows = 15, g.spacing = 10, g.x0 = 500595, g.y0 = 5000475;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) g.z.push_back(200 + 0.05 * c * 10 - 0.03 * r * 10);
  TerrainSamples t = test::grid_terrain(g);
  if (post_fixed) {
    t.point_flags.assign(t.points.size(), kPointTerrain);
    for (std::size_t i = 0; i < t.points.size(); ++i)
      if (t.points[i].x == 500655 && t.points[i].y == 5000585) t.point_flags[i] |= kPointBorder;
  }
  const std::vector<Vec3> river = {{500888.740875627, 5000491.50364975, 205}, {500605, 5000605, 200}};
  const std::vector<Vec3> road = {{500677.016921603, 5000496.30777768, 230},
                                  {500629.544347449, 5000605.79233632, 230}};
  RulesSection rules = test::plain_rules();
  rules.bridges = {{NetworkClass::road, NetworkClass::river}};
  return build_finest_level(t,
                            {make_network("rivers", NetworkClass::river, {river}),
                             make_network("roads", NetworkClass::road, {road})},
                            rules, "WKT");
}

// A valid model whose one bridge is where seed350_model's road and river cross.
void expect_bridge_where_the_lines_cross(const TNModel& m) {
  ASSERT_EQ(test::model_problems(m), "");
  ASSERT_EQ(m.bridges.size(), 1u);
  const Vec3& b = m.points[m.bridges[0].vertex];
  EXPECT_NEAR(b.x, 500635.1102311, 1e-6);
  EXPECT_NEAR(b.y, 5000592.9559076, 1e-6);
}

// The post stayed beside the river constraint as a sliver's third vertex, and the road's
// crossing found no room there and was moved to the corner, 32 m away. With snap 0 the
// post goes (one exactly on a line stays), and the bridge is at the true crossing.
TEST(Snap, APostOffANetworkLineByARoundingGoesEvenWithSnapZero) {
  const TNModel m = seed350_model(false);
  expect_bridge_where_the_lines_cross(m);
  EXPECT_EQ(test::find_point(m, {500655, 5000585}), kNone);  // the post beside the line
  EXPECT_NE(test::find_point(m, {500655, 5000595}), kNone);  // a post off it stays
}

// The same with the post a fixed point (a tile border point, never dropped): the
// rounded crossing fits in neither triangle beside the river, but a double a rounding to
// the other side of the river's edge does. It was moved to the corner, 32 m away.
TEST(Snap, ACrossingBesideAFixedPostStaysWhereTheLinesCross) {
  const TNModel m = seed350_model(true);
  expect_bridge_where_the_lines_cross(m);
  EXPECT_NE(test::find_point(m, {500655, 5000585}), kNone);  // the fixed post stays
  for (const std::string& w : m.report.warnings) EXPECT_EQ(w.find("was moved"), std::string::npos) << w;
}

// The same on random lines: a fixed point at a rounded point of a river (off its line by
// a rounding, or on it), and a road crossing the river elsewhere along that edge (near
// the point too). The bridge is where the two lines cross, to a micrometre, every time.
TEST(Snap, CrossingsBesideFixedPointsOnRandomLinesStayWhereTheLinesCross) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> u(0, 1);
  test::Grid g;
  g.cols = 32, g.rows = 16, g.spacing = 10, g.x0 = 500600, g.y0 = 5000480;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) g.z.push_back(200 + 0.5 * c - 0.3 * r);
  const TerrainSamples grid = test::grid_terrain(g);
  RulesSection rules = test::plain_rules();
  rules.bridges = {{NetworkClass::road, NetworkClass::river}};
  int off_line = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto at = [&](double fx, double fy) { return Vec2{g.x0 + 5 + fx * 300, g.y0 + 5 + fy * 140}; };
    const Vec2 a = at(u(rng), u(rng) * 0.3), b = at(u(rng), 0.7 + u(rng) * 0.3);
    const double t = 0.2 + 0.6 * u(rng);
    const double s = std::clamp(t + (u(rng) < 0.5 ? 0.02 : 0.3) * (u(rng) - 0.5), 0.1, 0.9);
    const Vec2 f{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};  // rounded: a rounding off the line
    off_line += orient2d_filtered(a, b, f) != 0;
    const Vec2 x{a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)};
    const double nx = -(b.y - a.y), ny = b.x - a.x, n = std::hypot(nx, ny);
    const double w = 20 + 40 * u(rng), k = u(rng) - 0.5;
    const Vec2 r0{x.x + w * (nx / n + k * ny / n), x.y + w * (ny / n - k * nx / n)};
    const Vec2 r1{x.x - w * (nx / n + k * ny / n), x.y - w * (ny / n - k * nx / n)};
    TerrainSamples terrain = grid;
    terrain.point_flags.assign(terrain.points.size(), kPointTerrain);
    terrain.points.push_back({f.x, f.y, 210});
    terrain.point_flags.push_back(kPointTerrain | kPointBorder);
    const TNModel m = build_finest_level(
        terrain,
        {make_network("rivers", NetworkClass::river, {{{a.x, a.y, 205}, {b.x, b.y, 200}}}),
         make_network("roads", NetworkClass::road, {{{r0.x, r0.y, 230}, {r1.x, r1.y, 230}}})},
        rules, "WKT");
    ASSERT_EQ(test::model_problems(m), "") << trial;
    ASSERT_EQ(m.bridges.size(), 1u) << trial;
    // The crossing of the lines ab and r0 r1.
    const double den = (b.x - a.x) * (r1.y - r0.y) - (b.y - a.y) * (r1.x - r0.x);
    const double q = ((r0.x - a.x) * (r1.y - r0.y) - (r0.y - a.y) * (r1.x - r0.x)) / den;
    const Vec3& p = m.points[m.bridges[0].vertex];
    EXPECT_NEAR(p.x, a.x + q * (b.x - a.x), 1e-6) << trial;
    EXPECT_NEAR(p.y, a.y + q * (b.y - a.y), 1e-6) << trial;
    for (const std::string& w : m.report.warnings) EXPECT_EQ(w.find("was moved"), std::string::npos) << w;
  }
  EXPECT_GT(off_line, 100);  // most fixed points are off the line by a rounding
}

TEST(Snap, RasterCornersAreKeptAndFlagged) {
  const test::Grid g = test::fractal_grid(21, 21, 10.0, 2);
  const TerrainSamples t = test::grid_terrain(g);
  // A road through the south-west corner post and close to the north-east one.
  const std::vector<Vec3> road = {{0, 0, 5}, {100.5, 100.5, 5}, {199, 199.5, 5}};
  RulesSection rules = test::plain_rules();
  rules.snap = 5;
  const TNModel m = build_finest_level(t, {make_network("roads", NetworkClass::road, {road})}, rules, "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  int corners = 0;
  for (VertexId v = 0; v < m.points.size(); ++v)
    if (m.points.flags(v) & kPointCorner) {
      ++corners;
      EXPECT_TRUE(m.points.flags(v) & kPointTerrain);
    }
  EXPECT_EQ(corners, 4);
  // The corner post coincides with the road's first vertex: the network z overrules.
  const VertexId sw = test::find_point(m, {0, 0});
  ASSERT_NE(sw, kNone);
  EXPECT_DOUBLE_EQ(m.points[sw].z, 5);
  EXPECT_TRUE(m.points.flags(sw) & kPointNetwork);
  EXPECT_NE(test::find_point(m, {200, 200}), kNone);
  EXPECT_GT(m.report.samples_snapped, 10u);
}

}  // namespace
}  // namespace tnm
