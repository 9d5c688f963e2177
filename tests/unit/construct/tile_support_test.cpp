// Tile support: network heights on whole features, lake levels, border line vertices
// against a brute-force Delaunay triangulation.
#include "construct/tile_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "construct_fixtures.hpp"

namespace tnm {
namespace {

using test::make_network;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

double plane(Vec2 p) { return 2.0 * p.x + 3.0 * p.y + 5.0; }

HeightSampler plane_sampler(int* calls = nullptr, std::vector<Vec2>* seen = nullptr) {
  return [=](std::span<const Vec2> q) {
    if (calls) ++*calls;
    if (seen) seen->assign(q.begin(), q.end());
    std::vector<double> z;
    for (const Vec2& p : q) z.push_back(plane(p));
    return z;
  };
}

RulesSection fix_rules(FlowDirection flow = FlowDirection::digitized) {
  RulesSection r = test::plain_rules(MonotoneRule::fix);
  r.rivers_flow = flow;
  return r;
}

std::vector<Vec3> square_ring(double x0, double y0, double x1, double y1, double z = kNaN) {
  return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
}

TEST(PrepareNetworkHeights, SamplesNaNHeightsInOneCallInPartOrder) {
  std::vector<NetworkData> nets{
      make_network("roads", NetworkClass::road, {{{0, 0, kNaN}, {10, 0, 7.0}, {20, 5, kNaN}}, {{1, 1, kNaN}, {2, 9, kNaN}}}),
      make_network("rails", NetworkClass::rail, {{{5, 5, kNaN}, {6, 6, kNaN}}})};
  int calls = 0;
  std::vector<Vec2> seen;
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(&calls, &seen), test::plain_rules(), &report);
  EXPECT_EQ(calls, 1);
  const std::vector<Vec2> expected{{0, 0}, {20, 5}, {1, 1}, {2, 9}, {5, 5}, {6, 6}};
  EXPECT_EQ(seen, expected);
  for (const auto& nd : nets)
    for (const auto& f : nd.layer.features)
      for (const auto& p : f.parts)
        for (const Vec3& q : p.points) {
          ASSERT_FALSE(std::isnan(q.z));
          if (q.xy() == Vec2{10, 0}) EXPECT_EQ(q.z, 7.0);  // given z kept
          else EXPECT_EQ(q.z, plane(q.xy()));
        }
}

TEST(PrepareNetworkHeights, LakeLevelIsLowestShoreAndInteriorVerticesTakeIt) {
  std::vector<NetworkData> nets{
      make_network("lakes", NetworkClass::lake, {square_ring(10, 10, 30, 20)}, true, ZSource::sample),
      make_network("rivers", NetworkClass::river, {{{0, 15, kNaN}, {20, 15, kNaN}, {40, 15, kNaN}}}),
      make_network("roads", NetworkClass::road, {{{15, 12, 99.0}, {25, 12, kNaN}}})};
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), test::plain_rules(), &report);
  const double level = plane({10, 10});  // the lowest shore height of the plane
  for (const Vec3& q : nets[0].layer.features[0].parts[0].points) EXPECT_EQ(q.z, level);
  // The river gains its shore crossings (10, 15) and (30, 15), at the level.
  const auto& river = nets[1].layer.features[0].parts[0].points;
  ASSERT_EQ(river.size(), 5u);
  EXPECT_EQ(river[0].z, plane({0, 15}));
  EXPECT_EQ(river[1], (Vec3{10, 15, level}));
  EXPECT_EQ(river[2].z, level);  // inside the lake
  EXPECT_EQ(river[3], (Vec3{30, 15, level}));
  EXPECT_EQ(river[4].z, plane({40, 15}));
  const auto& road = nets[2].layer.features[0].parts[0].points;
  EXPECT_EQ(road[0].z, 99.0);   // own z over the lake: a causeway, kept
  EXPECT_EQ(road[1].z, level);  // sampled inside the lake: the level

  const LakeLevels lakes(nets);
  EXPECT_EQ(lakes.level_at({20, 15}), level);
  EXPECT_EQ(lakes.level_at({29.9, 19.9}), level);
  EXPECT_FALSE(lakes.level_at({5, 15}));
  EXPECT_FALSE(lakes.level_at({10, 15}));  // on the shore: not strictly inside
  EXPECT_FALSE(lakes.level_at({30, 20}));
}

TEST(PrepareNetworkHeights, LakeWithOwnHeightsUsesTheirMinimum) {
  auto ring = square_ring(0, 0, 10, 10, 50.0);
  ring[2].z = 48.0;
  std::vector<NetworkData> nets{make_network("lakes", NetworkClass::lake, {ring}, true)};
  int calls = 0;
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(&calls), test::plain_rules(), &report);
  EXPECT_EQ(calls, 0);
  for (const Vec3& q : nets[0].layer.features[0].parts[0].points) EXPECT_EQ(q.z, 48.0);
  EXPECT_EQ(report.warnings.size(), 1u);
  const LakeLevels lakes(nets);
  EXPECT_EQ(lakes.level_at({5, 5}), 48.0);
}

bool non_increasing(const std::vector<Vec3>& p) {
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i + 1].z > p[i].z) return false;
  return true;
}

TEST(PrepareNetworkHeights, RiverUphillStepIsFixed) {
  std::vector<NetworkData> nets{
      make_network("rivers", NetworkClass::river, {{{0, 0, 10}, {1, 0, 9}, {2, 0, 12}, {3, 0, 8}, {4, 0, 7}}})};
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), fix_rules(), &report);
  const auto& p = nets[0].layer.features[0].parts[0].points;
  EXPECT_TRUE(non_increasing(p));
  EXPECT_EQ(report.river_violations, 1u);
  EXPECT_GE(report.river_fixed, 2u);
  // PAVA: 9 and 12 pool to 10.5, then 10 and 10.5 pool to 31/3.
  EXPECT_NEAR(p[0].z, 31.0 / 3, 1e-12);
  EXPECT_NEAR(p[2].z, 31.0 / 3, 1e-12);
  EXPECT_EQ(p[3].z, 8.0);
  EXPECT_NEAR(report.river_max_change, 12 - 31.0 / 3, 1e-12);
  EXPECT_FALSE(report.warnings.empty());

  // report only: counted, not changed.
  std::vector<NetworkData> again{
      make_network("rivers", NetworkClass::river, {{{0, 0, 10}, {1, 0, 9}, {2, 0, 12}, {3, 0, 8}}})};
  ConstructionReport r2;
  RulesSection rules = fix_rules();
  rules.rivers_monotone = MonotoneRule::report;
  prepare_network_heights(again, plane_sampler(), rules, &r2);
  EXPECT_EQ(r2.river_violations, 1u);
  EXPECT_EQ(again[0].layer.features[0].parts[0].points[2].z, 12.0);
}

TEST(PrepareNetworkHeights, JunctionOfTwoRiverFeaturesIsConsistent) {
  // A main river and a tributary that joins it at (10, 0), digitized upstream (auto
  // flow finds the direction); the tributary's last vertex is higher than the main
  // river there, and its sampled heights come from the plane.
  std::vector<NetworkData> nets{make_network(
      "rivers", NetworkClass::river,
      {{{0, 0, 20}, {10, 0, 15}, {20, 0, 18}, {30, 0, 5}},   // main, one uphill step
       {{10, 0, 17}, {10, 10, kNaN}, {10, 20, kNaN}}})};     // tributary up the plane
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), fix_rules(FlowDirection::auto_detect), &report);
  const auto& main = nets[0].layer.features[0].parts[0].points;
  const auto& trib = nets[0].layer.features[1].parts[0].points;
  EXPECT_EQ(main[1].z, trib[0].z);  // one height at the junction
  EXPECT_TRUE(non_increasing(main));
  EXPECT_TRUE(trib[2].z >= trib[1].z && trib[1].z >= trib[0].z);  // downstream = towards the junction
  EXPECT_GT(report.river_violations, 0u);
  for (const auto& f : nets[0].layer.features)
    for (const Vec3& q : f.parts[0].points) EXPECT_FALSE(std::isnan(q.z));
}

TEST(PrepareNetworkHeights, RiverThroughLakeIsPinnedAtTheLevel) {
  std::vector<NetworkData> nets{
      make_network("lakes", NetworkClass::lake, {square_ring(10, -5, 20, 5, 3.0)}, true),
      make_network("rivers", NetworkClass::river, {{{0, 0, 10}, {15, 0, 9}, {30, 0, 1}}})};
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), fix_rules(), &report);
  const auto& river = nets[1].layer.features[0].parts[0].points;
  EXPECT_EQ(river[1].z, 3.0);
  EXPECT_TRUE(non_increasing(river));
}

TEST(PrepareNetworkHeights, RiverCrossingALakeShoreGetsThePointInBothAtTheLevel) {
  // A river with its own heights across a lake's shore between its vertices, its
  // straight profile below the level at the shore (6.67 at x = 10 against 8): the tiles
  // make a pinned vertex of both there, and the whole-feature fix must see it.
  std::vector<NetworkData> nets{
      make_network("lakes", NetworkClass::lake, {square_ring(10, -5, 20, 5, 8.0)}, true),
      make_network("rivers", NetworkClass::river, {{{0, 0, 10}, {30, 0, 0}}})};
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), fix_rules(), &report);
  const std::vector<Vec3> river{{0, 0, 10}, {10, 0, 8}, {20, 0, 8}, {30, 0, 0}};
  EXPECT_EQ(nets[1].layer.features[0].parts[0].points, river);
  const std::vector<Vec3> ring{{10, -5, 8}, {20, -5, 8}, {20, 0, 8}, {20, 5, 8}, {10, 5, 8}, {10, 0, 8}};
  EXPECT_EQ(nets[0].layer.features[0].parts[0].points, ring);  // the closing edge's point last

  // A lake sampled from the terrain: its new shore vertex is never sampled (it could
  // lower the level), and the level is the lowest of its own vertices.
  std::vector<NetworkData> sampled{
      make_network("lakes", NetworkClass::lake, {square_ring(10, -5, 20, 5)}, true, ZSource::sample),
      make_network("rivers", NetworkClass::river, {{{0, 0, 100}, {30, 0, 0}}})};
  std::vector<Vec2> seen;
  prepare_network_heights(sampled, plane_sampler(nullptr, &seen), fix_rules(), &report);
  const std::vector<Vec2> shore{{10, -5}, {20, -5}, {20, 5}, {10, 5}};
  EXPECT_EQ(seen, shore);
  const double level = plane({10, -5});
  for (const Vec3& q : sampled[0].layer.features[0].parts[0].points) EXPECT_EQ(q.z, level);
  EXPECT_EQ(sampled[0].layer.features[0].parts[0].points.size(), 6u);
  const auto& through = sampled[1].layer.features[0].parts[0].points;
  ASSERT_EQ(through.size(), 4u);
  EXPECT_EQ(through[1], (Vec3{10, 0, level}));
  EXPECT_EQ(through[2], (Vec3{20, 0, level}));
  EXPECT_EQ(LakeLevels(sampled).level_at({15, 0}), level);
}

// A road crossing a lake's shore gets the crossings at the level too (the lake wins the
// tile's shared vertex), so points interpolated on it later inside the lake (border
// posts on a road along a border) are at the level; a class bridged over lakes does not.
TEST(PrepareNetworkHeights, ARoadCrossingALakeShoreGetsTheCrossingsAtTheLevel) {
  const auto road_points = [](const RulesSection& rules) {
    std::vector<NetworkData> nets{
        make_network("lakes", NetworkClass::lake, {square_ring(10, -5, 20, 5, 8.0)}, true),
        make_network("roads", NetworkClass::road, {{{0, 0, 30}, {30, 0, 40}}})};
    ConstructionReport report;
    prepare_network_heights(nets, plane_sampler(), rules, &report);
    return nets[1].layer.features[0].parts[0].points;
  };
  const std::vector<Vec3> crossed{{0, 0, 30}, {10, 0, 8}, {20, 0, 8}, {30, 0, 40}};
  EXPECT_EQ(road_points(fix_rules()), crossed);
  RulesSection bridged = fix_rules();
  bridged.bridges = {{NetworkClass::road, NetworkClass::lake}};
  EXPECT_EQ(road_points(bridged).size(), 2u);
}

// Lakes that touch or overlap are one water body at the lowest level, with a warning;
// a lake on an island of another (in its hole) is a water body of its own.
TEST(PrepareNetworkHeights, TouchingOrOverlappingLakesTakeTheLowestLevel) {
  const auto levels = [](std::vector<std::vector<Vec3>> rings, std::size_t* warned) {
    NetworkData lakes = make_network("lakes", NetworkClass::lake, rings, true);
    std::vector<NetworkData> nets{lakes};
    ConstructionReport report;
    prepare_network_heights(nets, plane_sampler(), fix_rules(), &report);
    *warned = 0;
    for (const auto& w : report.warnings) *warned += w.find("touch or overlap") != std::string::npos;
    std::vector<double> out;
    for (const auto& f : nets[0].layer.features) out.push_back(f.parts[0].points[0].z);
    return out;
  };
  std::size_t warned = 0;
  // Sharing the edge x = 10 (one vertex on the other's edge, no common vertex).
  EXPECT_EQ(levels({square_ring(0, 0, 10, 10, 8.0), square_ring(10, 2, 20, 8, 5.0)}, &warned),
            (std::vector<double>{5.0, 5.0}));
  EXPECT_EQ(warned, 1u);
  // Crossing shores.
  EXPECT_EQ(levels({square_ring(0, 0, 10, 10, 8.0), square_ring(5, 5, 15, 15, 6.0)}, &warned),
            (std::vector<double>{6.0, 6.0}));
  // One wholly inside the other.
  EXPECT_EQ(levels({square_ring(0, 0, 10, 10, 8.0), square_ring(2, 2, 4, 4, 9.0)}, &warned),
            (std::vector<double>{8.0, 8.0}));
  // Apart: each its own.
  EXPECT_EQ(levels({square_ring(0, 0, 10, 10, 8.0), square_ring(12, 0, 20, 10, 5.0)}, &warned),
            (std::vector<double>{8.0, 5.0}));
  EXPECT_EQ(warned, 0u);
  // On an island: the outer lake's hole holds the small one.
  std::vector<NetworkData> nets{
      make_network("lakes", NetworkClass::lake, {square_ring(0, 0, 30, 30, 8.0)}, true)};
  FeaturePart hole;
  hole.points = square_ring(5, 5, 25, 25, 8.0);
  hole.closed = true;
  nets[0].layer.features[0].parts.push_back(hole);
  Feature small;
  small.fid = 2;
  FeaturePart ring;
  ring.points = square_ring(10, 10, 12, 12, 20.0);
  ring.closed = true;
  small.parts.push_back(ring);
  small.values = {"f2"};
  nets[0].layer.features.push_back(small);
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), fix_rules(), &report);
  EXPECT_EQ(nets[0].layer.features[1].parts[0].points[0].z, 20.0);
}

TEST(PrepareNetworkHeights, ARiseLeftBetweenPinsBecomesAStepAtTheHigherPin) {
  // From lake A (level 5) to lake B (level 8): no profile avoids the rise. It becomes a
  // step 1 cm before B's shore, so the points the tiles interpolate between the shores
  // (border crossings, bridges) stay at 5 m instead of each rising.
  std::vector<NetworkData> nets{
      make_network("lakes", NetworkClass::lake,
                   {square_ring(-5, -5, 5, 5, 5.0), square_ring(20, -5, 30, 5, 8.0)}, true),
      make_network("rivers", NetworkClass::river, {{{0, 0, 10}, {25, 0, 7}, {40, 0, 1}}})};
  ConstructionReport report;
  prepare_network_heights(nets, plane_sampler(), fix_rules(), &report);
  const auto& river = nets[1].layer.features[0].parts[0].points;
  ASSERT_EQ(river.size(), 7u) << "the river, its three shore crossings and the step";
  EXPECT_EQ(river[1], (Vec3{5, 0, 5}));
  EXPECT_NEAR(river[2].x, 19.99, 1e-9);
  EXPECT_EQ(river[2].y, 0.0);
  EXPECT_EQ(river[2].z, 5.0);
  EXPECT_EQ(river[3], (Vec3{20, 0, 8}));
  EXPECT_EQ(river[6], (Vec3{40, 0, 1}));
  // With monotone: report nothing is inserted.
  std::vector<NetworkData> again{
      nets[0], make_network("rivers", NetworkClass::river, {{{0, 0, 10}, {25, 0, 7}, {40, 0, 1}}})};
  RulesSection rules = fix_rules();
  rules.rivers_monotone = MonotoneRule::report;
  prepare_network_heights(again, plane_sampler(), rules, &report);
  EXPECT_EQ(again[1].layer.features[0].parts[0].points.size(), 6u);
}

// ---- line_vertices against a brute-force Delaunay triangulation ------------------------

struct Edge {
  int a, b;
  friend bool operator<(const Edge& x, const Edge& y) { return std::pair{x.a, x.b} < std::pair{y.a, y.b}; }
  friend bool operator==(const Edge&, const Edge&) = default;
};

// All Delaunay edges by the empty circle test (random points: no four cocircular).
std::vector<Edge> brute_force_delaunay_edges(const std::vector<Vec3>& p) {
  const int n = static_cast<int>(p.size());
  std::vector<Edge> edges;
  auto orient = [&](int a, int b, int c) {
    return (p[b].x - p[a].x) * (p[c].y - p[a].y) - (p[b].y - p[a].y) * (p[c].x - p[a].x);
  };
  auto incircle = [&](int a, int b, int c, int d) {  // > 0: d inside circle abc (abc ccw)
    const double adx = p[a].x - p[d].x, ady = p[a].y - p[d].y, bdx = p[b].x - p[d].x, bdy = p[b].y - p[d].y;
    const double cdx = p[c].x - p[d].x, cdy = p[c].y - p[d].y;
    return (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) - (bdx * bdx + bdy * bdy) * (adx * cdy - cdx * ady) +
           (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
  };
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c = b + 1; c < n; ++c) {
        double o = orient(a, b, c);
        if (o == 0) continue;
        int x = a, y = b, z = c;
        if (o < 0) std::swap(y, z);
        bool empty = true;
        for (int d = 0; d < n && empty; ++d)
          if (d != a && d != b && d != c && incircle(x, y, z, d) > 0) empty = false;
        if (!empty) continue;
        edges.push_back({a, b});
        edges.push_back({a, c});
        edges.push_back({b, c});
      }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

TEST(LineVertices, MatchBruteForceOnRandomPoints) {
  test::Rng rng(4242);
  std::vector<Vec3> s;
  for (int i = 0; i < 70; ++i) {
    const double x = rng.uniform(0, 100), y = rng.uniform(0, 100);
    s.push_back({x, y, plane({x, y}) + rng.uniform(-1, 1)});
  }
  s.push_back({40, 37.5, 1.0});  // exactly on the vertical line x = 40
  s.push_back({62.25, 70, 2.0});  // exactly on the horizontal line y = 70
  const std::vector<Edge> edges = brute_force_delaunay_edges(s);
  const double eps = 1e-9;
  struct Line {
    Vec2 a, b;
  };
  for (const Line& line : {Line{{40, 10}, {40, 90}}, Line{{40, 90}, {40, 10}}, Line{{55.5, 0}, {55.5, 100}},
                           Line{{0, 70}, {100, 70}}, Line{{80, 33.3}, {20, 33.3}}}) {
    const bool vertical = line.a.x == line.b.x;
    auto u = [&](const Vec3& p) { return vertical ? p.x : p.y; };
    auto w = [&](const Vec3& p) { return vertical ? p.y : p.x; };
    const double u0 = vertical ? line.a.x : line.a.y;
    const double wa = vertical ? line.a.y : line.a.x, wb = vertical ? line.b.y : line.b.x;
    const double lo = std::min(wa, wb), hi = std::max(wa, wb);
    std::vector<std::pair<double, double>> expect;  // (w, z)
    for (const Vec3& p : s)
      if (std::abs(u(p) - u0) <= eps && w(p) >= lo && w(p) <= hi) expect.push_back({w(p), p.z});
    for (const Edge& e : edges) {
      const Vec3 &p = s[e.a], &q = s[e.b];
      if (!((u(p) < u0 - eps && u(q) > u0 + eps) || (u(q) < u0 - eps && u(p) > u0 + eps))) continue;
      const double t = (u0 - u(p)) / (u(q) - u(p));
      const double ww = w(p) + t * (w(q) - w(p));
      if (ww >= lo && ww <= hi) expect.push_back({ww, p.z + t * (q.z - p.z)});
    }
    std::sort(expect.begin(), expect.end());
    if (wb < wa) std::reverse(expect.begin(), expect.end());
    const std::vector<Vec3> got = line_vertices(s, line.a, line.b, eps);
    ASSERT_EQ(got.size(), expect.size()) << "line " << line.a.x << "," << line.a.y;
    ASSERT_GT(got.size(), 3u);
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(vertical ? got[k].x : got[k].y, u0);  // exactly on the line
      EXPECT_NEAR(w(got[k]), expect[k].first, 1e-9);
      EXPECT_NEAR(got[k].z, expect[k].second, 1e-9);
      if (k > 0) EXPECT_TRUE(wb > wa ? w(got[k]) > w(got[k - 1]) : w(got[k]) < w(got[k - 1]));
    }
    // Deterministic: the same answer from the samples in another order.
    std::vector<Vec3> rev(s.rbegin(), s.rend());
    EXPECT_EQ(line_vertices(rev, line.a, line.b, eps), got);
  }
}

// A post grid with the line on a post column or row: the closed form (the posts on the
// line, no crossing) must agree with the triangulation's answer, forced by one more
// sample within snap_eps of the line far beyond the segment (it disables the closed form
// and adds no vertex or crossing in range), with and without posts missing (nodata)
// beside the line or on it, with spacing along the line over twice the spacing across
// (crossings possible), and with a duplicate post; and, on whole grids, with the
// brute-force Delaunay edges.
TEST(LineVertices, PostGridClosedFormAgreesWithTheTriangulation) {
  test::Rng rng(77);
  for (int round = 0; round < 16; ++round) {
    std::vector<Vec3> s;
    const double dx = 10, dy = round % 4 == 0 ? 10 : (round % 4 == 1 ? 7 : (round % 4 == 2 ? 18 : 25));
    const bool holes = round >= 8;
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 7; ++c) {
        if (holes && rng.uniform(0, 1) < 0.15) continue;
        const double x = 100 + c * dx, y = 200 + r * dy;
        s.push_back({x, y, plane({x, y}) + rng.uniform(-3, 3)});
      }
    const bool duplicate = round % 5 == 2;
    if (duplicate) s.push_back({130, 200 + 3 * dy, 999.0});  // a second height at a post on both lines
    const std::vector<Edge> edges = brute_force_delaunay_edges(s);
    const double eps = 1e-9;
    for (const bool vertical : {true, false}) {
      const double u0 = vertical ? 130 : 200 + 3 * dy;
      const Vec2 a = vertical ? Vec2{u0, 200 + dy} : Vec2{100 + dx, u0};
      const Vec2 b = vertical ? Vec2{u0, 200 + 5 * dy} : Vec2{100 + 5 * dx, u0};
      const std::string what = fmt::format("round {} {}", round, vertical ? "vertical" : "horizontal");
      const std::vector<Vec3> got = line_vertices(s, a, b, eps);
      std::vector<Vec3> forced_in = s;
      forced_in.push_back(vertical ? Vec3{u0 + eps / 2, 1e4, 0} : Vec3{1e4, u0 + eps / 2, 0});
      const std::vector<Vec3> forced = line_vertices(forced_in, a, b, eps);
      ASSERT_EQ(got.size(), forced.size()) << what;
      for (std::size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].x, forced[k].x) << what;
        EXPECT_EQ(got[k].y, forced[k].y) << what;
        EXPECT_EQ(got[k].z, forced[k].z) << what;
      }
      if (holes || duplicate) continue;  // brute force lists every diagonal of cocircular posts
      auto u = [&](const Vec3& p) { return vertical ? p.x : p.y; };
      auto w = [&](const Vec3& p) { return vertical ? p.y : p.x; };
      const double lo = vertical ? a.y : a.x, hi = vertical ? b.y : b.x;
      std::map<double, double> expect;  // w -> z: the samples on the line, then crossings
      for (const Vec3& p : s)
        if (u(p) == u0 && w(p) >= lo && w(p) <= hi) expect.emplace(w(p), p.z);
      for (const Edge& e : edges) {
        const Vec3 &p = s[e.a], &q = s[e.b];
        if (!((u(p) < u0 - eps && u(q) > u0 + eps) || (u(q) < u0 - eps && u(p) > u0 + eps))) continue;
        const double t = (u0 - u(p)) / (u(q) - u(p));
        const double ww = w(p) + t * (w(q) - w(p));
        if (ww >= lo && ww <= hi) expect.emplace(ww, p.z + t * (q.z - p.z));
      }
      ASSERT_EQ(got.size(), expect.size()) << what;
      std::size_t k = 0;
      for (const auto& [ww, z] : expect) {
        EXPECT_EQ(w(got[k]), ww) << what;
        EXPECT_EQ(got[k].z, z) << what;
        ++k;
      }
    }
  }
}

TEST(LineVertices, SnapsNearbySamplesAndNeedsATriangle) {
  std::vector<Vec3> s{{0, 0, 1}, {10, 0, 2}, {0, 10, 3}, {10, 10, 4}, {5 + 1e-12, 5, 9}};
  const auto v = line_vertices(s, {5, 0}, {5, 10}, 1e-9);
  ASSERT_FALSE(v.empty());
  bool snapped = false;
  for (const Vec3& p : v) {
    EXPECT_EQ(p.x, 5.0);
    snapped |= p.y == 5 && p.z == 9;
  }
  EXPECT_TRUE(snapped);
  EXPECT_TRUE(line_vertices(std::vector<Vec3>{{0, 0, 0}, {1, 1, 0}, {2, 2, 0}}, {1, 0}, {1, 5}, 1e-9).empty());
  EXPECT_TRUE(line_vertices(std::vector<Vec3>{{0, 0, 0}, {1, 1, 0}}, {1, 0}, {1, 5}, 1e-9).empty());
}

}  // namespace
}  // namespace tnm
