// The triangulation: mesh invariants, network vertices kept, links as constrained
// paths, crossings at the exact intersection rounded once, robustness on near-collinear
// overlapping lines.
#include "construct/cdt_build.hpp"
#include "construct/network_parts.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <limits>

#include "construct_fixtures.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;

std::vector<NetworkData> random_networks(const Box2& box, std::uint32_t seed) {
  std::vector<std::vector<Vec3>> rivers, roads, rails;
  for (int i = 0; i < 2; ++i) rivers.push_back(test::random_polyline(box, 25, seed * 31 + i));
  for (int i = 0; i < 3; ++i) roads.push_back(test::random_polyline(box, 20, seed * 37 + 10 + i));
  rails.push_back(test::random_polyline(box, 15, seed * 41 + 20));
  return {make_network("rivers", NetworkClass::river, rivers, false, ZSource::sample),
          make_network("roads", NetworkClass::road, roads, false, ZSource::sample),
          make_network("rails", NetworkClass::rail, rails, false, ZSource::sample)};
}

void expect_input_vertices_kept(const TNModel& m, const std::vector<NetworkData>& nets) {
  for (const auto& nd : nets)
    for (const auto& f : nd.layer.features)
      for (const auto& p : f.parts)
        for (const Vec3& q : p.points) {
          const std::uint32_t v = test::find_point(m, q.xy());
          ASSERT_NE(v, kNone) << nd.input.name << " fid " << f.fid << " vertex " << q.x << "," << q.y;
          EXPECT_TRUE(m.points.flags(v) & kPointNetwork);
        }
}

TEST(CdtBuild, RandomPointsAndNetworksGiveValidMesh) {
  const Box2 box{0, 0, 1000, 1000};
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const TerrainSamples t = test::scattered_terrain(box, 1500, seed);
    const auto nets = random_networks(box.inflated(-1), seed);
    RulesSection rules = test::plain_rules();
    rules.snap = seed % 2 ? 0.0 : 5.0;
    const TNModel m = build_finest_level(t, nets, rules, "WKT");
    ASSERT_EQ(test::model_problems(m), "") << "seed " << seed;
    expect_input_vertices_kept(m, nets);
    EXPECT_GT(m.report.crossings, 0u) << "seed " << seed;
    // Every vertex a triangle uses is a point and vice versa (no isolated points).
    std::vector<char> used(m.points.size(), 0);
    for (VertexId v : m.finest().mesh.origins()) used[v] = 1;
    EXPECT_EQ(std::count(used.begin(), used.end(), 1), static_cast<long>(m.points.size()));
  }
}

TEST(CdtBuild, GridWithRandomNetworksGivesValidMesh) {
  const test::Grid g = test::fractal_grid(80, 60, 10.0, 5);
  const TerrainSamples t = test::grid_terrain(g);
  const Box2 box{5, 5, 785, 585};  // farther than snap from the outer posts
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const auto nets = random_networks(box, seed + 100);
    RulesSection rules = test::plain_rules();
    rules.snap = 2.0;
    const TNModel m = build_finest_level(t, nets, rules, "WKT");
    ASSERT_EQ(test::model_problems(m), "") << "seed " << seed;
    expect_input_vertices_kept(m, nets);
    // Euler characteristic of a triangulated convex polygon with h hull vertices:
    // F = 2V - h - 2; the grid's hull has 2*(80+60)-4 posts (network vertices are inside).
    const std::size_t V = m.points.size(), F = m.finest().mesh.num_triangles();
    EXPECT_EQ(F, 2 * V - (2 * (80 + 60) - 4) - 2);
  }
}

TEST(CdtBuild, CrossingIsTheExactIntersectionRoundedOnce) {
  const Box2 box{500000, 4099900, 501000, 4100700};
  const TerrainSamples t = test::scattered_terrain(box, 400, 3);
  const Vec3 a{500000.123, 4100000.777, 10}, b{500917.31, 4100499.4003, 20};
  const Vec3 c{500100.9, 4100600.12, 5}, d{500800.55, 4099950.3, 1};
  const std::vector<NetworkData> nets = {make_network("roads", NetworkClass::road, {{a, b}}),
                                         make_network("rivers", NetworkClass::river, {{c, d}})};
  const TNModel m = build_finest_level(t, nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  const Vec2 x = test::exact_intersection_rounded(a.xy(), b.xy(), c.xy(), d.xy());
  ASSERT_EQ(m.networks.size(), 2u);
  for (const CurveNetwork& n : m.networks) {
    int crossings = 0;
    for (const Node& node : n.nodes)
      if (node.kind == NodeKind::crossing) {
        ++crossings;
        EXPECT_EQ(m.points[node.vertex].xy(), x) << n.name;
      }
    EXPECT_EQ(crossings, 1) << n.name;
    EXPECT_EQ(n.links.size(), 2u) << n.name;
  }
  EXPECT_EQ(m.networks[0].nodes.size(), 3u);
  EXPECT_EQ(m.report.crossings, 2u);
}

// Every intersection vertex is the rounded exact intersection of two input segments.
TEST(CdtBuild, IntersectionVerticesAreRoundedOnceOnRandomLines) {
  const Box2 box{0, 0, 1000, 1000};
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const TerrainSamples t = test::scattered_terrain(box, 300, seed);
    const auto nets = random_networks(box.inflated(-1), seed + 7);
    const TNModel m = build_finest_level(t, nets, test::plain_rules(), "WKT");
    ASSERT_EQ(test::model_problems(m), "");
    std::vector<std::pair<Vec2, Vec2>> segs;
    std::vector<Vec2> inputs;
    for (const auto& nd : nets)
      for (const auto& f : nd.layer.features)
        for (const auto& p : f.parts) {
          for (std::size_t i = 0; i + 1 < p.points.size(); ++i) segs.push_back({p.points[i].xy(), p.points[i + 1].xy()});
          for (const auto& q : p.points) inputs.push_back(q.xy());
        }
    int checked = 0;
    for (VertexId v = 0; v < m.points.size(); ++v) {
      if ((m.points.flags(v) & kPointTerrain) || !(m.points.flags(v) & kPointNetwork)) continue;
      const Vec2 p = m.points[v].xy();
      if (std::find(inputs.begin(), inputs.end(), p) != inputs.end()) continue;
      std::vector<std::size_t> near;
      for (std::size_t s = 0; s < segs.size(); ++s)
        if (distance2_point_segment(p, segs[s].first, segs[s].second) < 1e-12) near.push_back(s);
      bool found = false;
      for (std::size_t i = 0; i < near.size() && !found; ++i)
        for (std::size_t j = i + 1; j < near.size() && !found; ++j)
          found = test::exact_intersection_rounded(segs[near[i]].first, segs[near[i]].second, segs[near[j]].first,
                                                   segs[near[j]].second) == p;
      EXPECT_TRUE(found) << "seed " << seed << " vertex " << v << " (" << p.x << ", " << p.y << ")";
      EXPECT_TRUE(m.points.flags(v) & kPointNode);
      ++checked;
    }
    EXPECT_GT(checked, 5) << "seed " << seed;
  }
}

// Like the GSHHG state lines stored twice: copies of one line with tiny offsets, so
// the copies are near-collinear and cross each other many times.
TEST(CdtBuild, NearCollinearOverlappingLinesStayValid) {
  const Box2 box{0, 0, 100000, 20000};
  const TerrainSamples t = test::scattered_terrain(box, 2000, 11);
  test::Rng rng(5);
  std::vector<std::vector<Vec3>> copies(4);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i <= 300; ++i) {
    const double x = 1000 + i * 300.0, y = 10000 + 3000 * std::sin(i * 0.05);
    for (std::size_t k = 0; k < copies.size(); ++k) {
      const double e = k == 0 ? 0.0 : rng.uniform(-1e-6, 1e-6) * k;
      // Copies 2 and 3 skip vertices, so their segments cut across the others'.
      if (k >= 2 && i % static_cast<int>(k) != 0 && i != 300) continue;
      copies[k].push_back({x + e, y - e, nan});
    }
  }
  const std::vector<NetworkData> nets = {
      make_network("borders", NetworkClass::other, {copies[0], copies[1]}, false, ZSource::sample),
      make_network("borders2", NetworkClass::other, {copies[2], copies[3]}, false, ZSource::sample)};
  const TNModel m = build_finest_level(t, nets, test::plain_rules(), "WKT");
  EXPECT_EQ(test::model_problems(m, false), "");
  EXPECT_GT(m.report.crossings, 50u);
}

TEST(CdtBuild, ExactDuplicateSamplesKeepTheFirst) {
  TerrainSamples t = test::scattered_terrain({0, 0, 100, 100}, 200, 2);
  t.points.push_back({t.points[10].x, t.points[10].y, -999});
  t.points.insert(t.points.begin(), {t.points[50].x, t.points[50].y, 777});  // duplicate of new index 51
  const TNModel m = build_finest_level(t, {}, test::plain_rules(), "WKT");
  EXPECT_EQ(test::model_problems(m), "");
  EXPECT_EQ(m.report.samples_duplicate, 2u);
  EXPECT_EQ(m.points.size(), 200u);
  EXPECT_EQ(m.points[0].z, 777);               // first in input order wins
  EXPECT_EQ(m.points[11].z, t.points[11].z);   // the later -999 copy is gone
  for (const Vec3& p : m.points.points()) EXPECT_NE(p.z, -999);
}

TEST(CdtBuild, TooFewOrCollinearSamplesAreInputErrors) {
  TerrainSamples t;
  t.points = {{0, 0, 1}, {1, 1, 2}};
  EXPECT_THROW(build_finest_level(t, {}, test::plain_rules(), ""), InputError);
  t.points = {{0, 0, 1}, {1, 1, 2}, {2, 2, 3}, {3, 3, 3}, {0, 0, 5}};
  EXPECT_THROW(build_finest_level(t, {}, test::plain_rules(), ""), InputError);
  t.points.push_back({3, 0, 1});
  EXPECT_NO_THROW(build_finest_level(t, {}, test::plain_rules(), ""));
}

}  // namespace
}  // namespace tnm

namespace tnm {
namespace {

// A warped grid (rotated and bent, as a reprojected DEM is) with nodata holes, and
// the same samples without the grid: the raster route must give the same vertices,
// networks, chains and counts as the full CDT, and a valid mesh.
struct WarpedScene {
  TerrainSamples raster, scattered;
  std::vector<NetworkData> nets;
};

// Rotated and bent by a few percent of the extent L (no folds).
Vec2 warp(double x, double y, double L) {
  const double a = 0.12;
  return {x * std::cos(a) - y * std::sin(a) + 0.05 * y * y / L, x * std::sin(a) + y * std::cos(a) + 0.03 * x * x / L};
}

WarpedScene warped_scene(int cols, int rows, std::uint32_t seed, bool holes) {
  WarpedScene s;
  const test::Grid g = test::fractal_grid(cols, rows, 10.0, seed);
  test::Rng rng(seed);
  TerrainSamples& t = s.raster;
  t.grid_cols = cols;
  t.grid_rows = rows;
  t.post_index.assign(static_cast<std::size_t>(cols) * rows, kNone);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const bool inner = c > 2 && r > 2 && c < cols - 3 && r < rows - 3;
      if (holes && inner && (c / 7 + r / 5) % 11 == 3 && rng.uniform() < 0.8) continue;  // nodata
      const Vec2 p = warp(c * 10.0, r * 10.0, 10.0 * std::max(cols, rows));
      t.post_index[static_cast<std::size_t>(r) * cols + c] = static_cast<std::uint32_t>(t.points.size());
      t.points.push_back({p.x, p.y, g.at(c, r)});
    }
  s.scattered.points = t.points;
  const Box2 box{20, 20, (cols - 3) * 10.0, (rows - 3) * 10.0};
  auto warped = [&](std::vector<Vec3> line) {
    for (auto& q : line) {
      const Vec2 w = warp(q.x, q.y, 10.0 * std::max(cols, rows));
      q.x = w.x;
      q.y = w.y;
    }
    return line;
  };
  std::vector<std::vector<Vec3>> rivers, roads, lakes;
  for (int i = 0; i < 3; ++i) rivers.push_back(warped(test::random_polyline(box, 40, seed * 7 + i)));
  for (int i = 0; i < 3; ++i) roads.push_back(warped(test::random_polyline(box, 30, seed * 11 + i)));
  std::vector<Vec3> ring;
  for (int k = 0; k < 16; ++k)
    ring.push_back({cols * 5.0 + 80 * std::cos(k * M_PI / 8), rows * 5.0 + 60 * std::sin(k * M_PI / 8),
                    std::numeric_limits<double>::quiet_NaN()});
  lakes.push_back(warped(ring));
  s.nets = {make_network("rivers", NetworkClass::river, rivers, false, ZSource::sample),
            make_network("roads", NetworkClass::road, roads, false, ZSource::sample),
            make_network("lakes", NetworkClass::lake, lakes, true, ZSource::sample)};
  return s;
}

RulesSection scene_rules(bool drop) {
  RulesSection r;
  r.snap = 3;
  r.lakes_drop_interior = drop;
  r.bridges = {{NetworkClass::road, NetworkClass::river}};
  return r;
}

TEST(CdtBuild, RasterRouteMatchesTheFullRoute) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const WarpedScene s = warped_scene(90, 70, seed, seed % 2 == 0);
    const RulesSection rules = scene_rules(seed == 3);
    const TNModel a = build_finest_level(s.raster, s.nets, rules, "WKT");
    const TNModel b = build_finest_level(s.scattered, s.nets, rules, "WKT");
    ASSERT_EQ(test::model_problems(a), "") << "seed " << seed;
    ASSERT_EQ(test::model_problems(b), "") << "seed " << seed;
    ASSERT_EQ(a.points.size(), b.points.size()) << "seed " << seed;
    for (VertexId v = 0; v < a.points.size(); ++v) {
      ASSERT_EQ(a.points[v], b.points[v]) << "seed " << seed << " vertex " << v;
      ASSERT_EQ(a.points.flags(v) & ~kPointCorner, b.points.flags(v)) << "seed " << seed << " vertex " << v;
    }
    EXPECT_EQ(a.finest().mesh.num_triangles(), b.finest().mesh.num_triangles());
    EXPECT_TRUE(a.networks == b.networks) << "seed " << seed;
    EXPECT_TRUE(a.finest().chains == b.finest().chains) << "seed " << seed;
    EXPECT_TRUE(a.bridges == b.bridges) << "seed " << seed;
    EXPECT_TRUE(a.report == b.report) << "seed " << seed;
    EXPECT_GT(a.report.crossings, 0u);
  }
}

// The raster route is taken (not the fallback) and keeps every sample and network
// vertex of the full route.
TEST(CdtBuild, RasterRouteIsTakenOnAWarpedGrid) {
  const WarpedScene s = warped_scene(60, 50, 9, true);
  std::vector<std::string> warnings;
  const NetworkParts net = gather_network_parts(s.nets, &warnings);
  auto points = [&] {
    WorkPoints w;
    w.first_network = static_cast<std::uint32_t>(s.raster.points.size());
    w.xyz = s.raster.points;
    w.xyz.insert(w.xyz.end(), net.xyz.begin(), net.xyz.end());
    w.flags.assign(w.first_network, kPointTerrain);
    w.flags.resize(w.xyz.size(), 0);
    return w;
  };
  WorkPoints pa = points(), pb = points();
  const CdtResult a = build_cdt(pa, net, &s.raster);
  const CdtResult b = build_cdt(pb, net, nullptr);
  EXPECT_TRUE(a.raster_route);
  EXPECT_FALSE(b.raster_route);
  EXPECT_EQ(a.triangles.size(), b.triangles.size());
  EXPECT_EQ(pa.flags, pb.flags);
  EXPECT_EQ(pa.xyz.size(), pb.xyz.size());
  ASSERT_EQ(a.chains.size(), b.chains.size());
  for (std::size_t c = 0; c < a.chains.size(); ++c) {
    ASSERT_EQ(a.chains[c].size(), b.chains[c].size()) << "part " << c;
    for (std::size_t k = 0; k < a.chains[c].size(); ++k) {
      EXPECT_EQ(a.chains[c][k].vertex, b.chains[c][k].vertex);
      EXPECT_EQ(a.chains[c][k].input, b.chains[c][k].input);
    }
  }
}

// Manual timing of the two routes on a million posts:
//   tnm_construct_tests --gtest_also_run_disabled_tests --gtest_filter=*RouteTiming*
//   TNM_TIMING_SIZE=2000 for a 2000 x 2000 grid.
TEST(CdtBuild, DISABLED_RouteTiming) {
  const int n = std::getenv("TNM_TIMING_SIZE") ? std::atoi(std::getenv("TNM_TIMING_SIZE")) : 1000;
  const WarpedScene s = warped_scene(n, n, 5, false);
  const RulesSection rules = scene_rules(false);
  for (const TerrainSamples* t : {&s.raster, &s.scattered}) {
    Timer timer;
    const std::clock_t cpu = std::clock();
    const TNModel m = build_finest_level(*t, s.nets, rules, "WKT");
    std::cout << "[ time ] " << (t == &s.raster ? "raster route" : "full CDT") << ": " << timer.seconds() << " s wall, "
              << static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC << " s cpu, " << m.points.size()
              << " points\n";
  }
}

}  // namespace
}  // namespace tnm
