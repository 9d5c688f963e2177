// build_finest_level end to end: determinism, a large synthetic grid and the real
// Rockies DEM with the GSHHG rivers, lakes and borders.
#include "construct/build_finest_level.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <limits>

#include "construct_fixtures.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Rivers, roads, a rail line, a lake: crossings, bridges, junctions, snapping, lakes
// and a river fix all in one.
std::vector<NetworkData> busy_scene(const Box2& box, std::uint32_t seed) {
  std::vector<std::vector<Vec3>> rivers, roads, rails, lakes;
  for (int i = 0; i < 3; ++i) rivers.push_back(test::random_polyline(box, 60, seed + i));
  for (int i = 0; i < 4; ++i) roads.push_back(test::random_polyline(box, 40, seed + 10 + i));
  rails.push_back(test::random_polyline(box, 30, seed + 20));
  const double cx = (box.min_x + box.max_x) / 2, cy = (box.min_y + box.max_y) / 2, r = box.width() / 7;
  std::vector<Vec3> ring;
  for (int k = 0; k < 24; ++k)
    ring.push_back({cx + r * std::cos(k * M_PI / 12) * (1 + 0.2 * std::sin(3.0 * k)),
                    cy + r * std::sin(k * M_PI / 12), kNaN});
  lakes.push_back(ring);
  return {make_network("rivers", NetworkClass::river, rivers, false, ZSource::sample),
          make_network("roads", NetworkClass::road, roads, false, ZSource::sample),
          make_network("rails", NetworkClass::rail, rails, false, ZSource::sample),
          make_network("lakes", NetworkClass::lake, lakes, true, ZSource::sample)};
}

RulesSection busy_rules() {
  RulesSection r;
  r.snap = 3.0;
  r.rivers_monotone = MonotoneRule::fix;
  r.rivers_flow = FlowDirection::auto_detect;
  r.bridges = {{NetworkClass::road, NetworkClass::river}, {NetworkClass::rail, NetworkClass::river}};
  return r;
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void print_summary(const char* what, const TNModel& m, double seconds, double cpu) {
  const auto& r = m.report;
  std::size_t nodes = 0, links = 0;
  for (const auto& n : m.networks) {
    nodes += n.nodes.size();
    links += n.links.size();
  }
  std::cout << "[ time ] " << what << ": " << seconds << " s wall, " << cpu << " s cpu; " << m.points.size() << " points, "
            << m.finest().mesh.num_triangles() << " triangles, " << nodes << " nodes, " << links << " links, "
            << m.bridges.size() << " bridges; read " << r.samples_read << ", snapped " << r.samples_snapped
            << ", lake set " << r.samples_lake_set << ", crossings " << r.crossings << ", junctions "
            << r.junctions << ", river violations " << r.river_violations << ", fixed " << r.river_fixed
            << " (max " << r.river_max_change << " m), " << r.warnings.size() << " warnings\n";
}

TEST(BuildFinestLevel, BuildingTwiceGivesIdenticalModels) {
  const test::Grid g = test::fractal_grid(150, 120, 10.0, 21);
  const TerrainSamples t = test::grid_terrain(g);
  const auto nets = busy_scene({5, 5, 1485, 1185}, 77);
  const TNModel a = build_finest_level(t, nets, busy_rules(), "WKT-A");
  const TNModel b = build_finest_level(t, nets, busy_rules(), "WKT-A");
  ASSERT_EQ(test::model_problems(a), "");
  EXPECT_EQ(a.crs_wkt, "WKT-A");
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_TRUE(std::equal(a.points.points().begin(), a.points.points().end(), b.points.points().begin()));
  EXPECT_TRUE(std::equal(a.points.all_flags().begin(), a.points.all_flags().end(), b.points.all_flags().begin()));
  EXPECT_TRUE(a.levels == b.levels);
  EXPECT_TRUE(a.networks == b.networks);
  EXPECT_TRUE(a.bridges == b.bridges);
  EXPECT_TRUE(a.report == b.report);
  // The scene exercises every rule.
  EXPECT_GT(a.report.crossings, 0u);
  EXPECT_GT(a.report.samples_snapped, 0u);
  EXPECT_GT(a.report.samples_lake_set, 0u);
  EXPECT_FALSE(a.bridges.empty());
  ASSERT_EQ(a.levels.size(), 1u);
  EXPECT_EQ(a.finest().tolerance, 0);
  // Points: kept terrain samples in input order first, then the network vertices.
  bool network_seen = false;
  for (VertexId v = 0; v < a.points.size(); ++v) {
    const bool terrain = a.points.flags(v) & kPointTerrain;
    if (!terrain) network_seen = true;
    EXPECT_FALSE(terrain && network_seen) << v;
  }
  // Triangles in canonical order: smallest id first, sorted.
  const Mesh& mesh = a.finest().mesh;
  for (TriangleId tr = 0; tr < mesh.num_triangles(); ++tr) {
    EXPECT_LT(mesh.vertex(tr, 0), mesh.vertex(tr, 1));
    EXPECT_LT(mesh.vertex(tr, 0), mesh.vertex(tr, 2));
    if (tr > 0) {
      const std::array<VertexId, 3> p{mesh.vertex(tr - 1, 0), mesh.vertex(tr - 1, 1), mesh.vertex(tr - 1, 2)};
      const std::array<VertexId, 3> q{mesh.vertex(tr, 0), mesh.vertex(tr, 1), mesh.vertex(tr, 2)};
      EXPECT_LT(p, q);
    }
  }
  // Constrained edges carry their class flag on both half-edges.
  for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h)
    if (mesh.is_constrained(h)) {
      EXPECT_NE(mesh.flags(h) & (kEdgeRiver | kEdgeRoad | kEdgeRail | kEdgeLake), 0);
      if (mesh.twin(h) != kNone) {
        EXPECT_EQ(mesh.flags(h), mesh.flags(mesh.twin(h)));
      }
    }
}

TEST(BuildFinestLevel, SyntheticMillionPostGrid) {
  const test::Grid g = test::fractal_grid(1000, 1000, 5.0, 3, 300.0);
  const TerrainSamples t = test::grid_terrain(g);
  const auto nets = busy_scene({5, 5, 4990, 4990}, 5);
  const auto level = spdlog::get_level();
  spdlog::set_level(spdlog::level::debug);  // per-stage timings
  Timer timer;
  const double cpu0 = cpu_seconds();
  const TNModel m = build_finest_level(t, nets, busy_rules(), "WKT");
  spdlog::set_level(level);
  print_summary("synthetic 1000 x 1000 grid", m, timer.seconds(), cpu_seconds() - cpu0);
  EXPECT_EQ(test::model_problems(m, /*crossings=*/false), "");
  EXPECT_GT(m.points.size(), 950000u);
}

std::string shared(const std::string& name) { return std::string(TNM_SHARED_DATA) + "/" + name; }

TEST(BuildFinestLevel, RockiesDemWithGshhgNetworks) {
  if (!std::filesystem::exists(shared("rockies_north_prism_dem.tif"))) GTEST_SKIP() << "no shared data";
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  TerrainInput tin;
  tin.path = shared("rockies_north_prism_dem.tif");
  const TerrainSamples t = read_terrain(tin, {}, utm, "skip");
  std::vector<std::string> warnings;
  auto layer = [&](const std::string& name, NetworkClass cls) {
    NetworkData nd;
    nd.input.name = name;
    nd.input.path = shared("rockies_north_gshhg.gpkg");
    nd.input.layer = name;
    nd.input.cls = cls;
    nd.input.z = ZSource::sample;
    nd.layer = read_network(nd.input, {}, utm, t.domain, "skip", &warnings);
    return nd;
  };
  const std::vector<NetworkData> nets = {layer("rivers", NetworkClass::river), layer("lakes", NetworkClass::lake),
                                         layer("borders", NetworkClass::other)};
  RulesSection rules;  // defaults: snap 0.5, monotone fix, auto flow
  rules.bridges = {{NetworkClass::road, NetworkClass::river}};
  Timer timer;
  const double cpu0 = cpu_seconds();
  const TNModel m = build_finest_level(t, nets, rules, utm);
  print_summary("rockies_north (EPSG:32613)", m, timer.seconds(), cpu_seconds() - cpu0);
  if (std::getenv("TNM_PRINT_WARNINGS"))
    for (const auto& w : m.report.warnings) std::cout << "  " << w << "\n";
  EXPECT_EQ(test::model_problems(m, /*crossings=*/true), "");
  EXPECT_GE(m.points.size(), t.points.size());
  EXPECT_EQ(m.networks.size(), 3u);
  // Rivers meet at junctions and cross lakes; the double-stored borders cross each other.
  EXPECT_GT(m.report.junctions, 0u);
  EXPECT_GT(m.report.crossings, 14u);
  // Every lake's vertices share one level.
  const CurveNetwork& lakes = m.networks[1];
  const LinkChains& lc = m.finest().chains[1];
  for (LinkId l = 0; l < lakes.links.size(); ++l) {
    const auto c = lc.chain(l);
    for (const VertexId v : c) EXPECT_TRUE(m.points.flags(v) & kPointLake);
  }
  // After the fix every river link runs downhill or flat, except across reported pins.
  std::size_t pinned_spans = 0;
  for (const auto& w : m.report.warnings) pinned_spans += w.find("between fixed heights") != std::string::npos;
  std::size_t uphill = 0;
  const LinkChains& rc = m.finest().chains[0];
  for (LinkId l = 0; l < rc.num_links(); ++l) {
    const auto c = rc.chain(l);
    bool up = false, down = false;
    for (std::size_t i = 0; i + 1 < c.size(); ++i) {
      up |= m.points[c[i + 1]].z > m.points[c[i]].z;
      down |= m.points[c[i + 1]].z < m.points[c[i]].z;
    }
    uphill += up && down;  // a monotone link is fine in either digitized direction
  }
  EXPECT_LE(uphill, pinned_spans);

  // The raster route (taken here: plain cells away from the networks) and the full CDT
  // of the same samples agree on every vertex, node, link and count.
  TerrainSamples scattered;
  scattered.points = t.points;
  const TNModel full = build_finest_level(scattered, nets, rules, utm);
  ASSERT_EQ(full.points.size(), m.points.size());
  for (VertexId v = 0; v < m.points.size(); ++v) {
    ASSERT_EQ(full.points[v], m.points[v]) << v;
    ASSERT_EQ(full.points.flags(v), m.points.flags(v) & ~kPointCorner) << v;
  }
  EXPECT_TRUE(full.networks == m.networks);
  EXPECT_TRUE(full.finest().chains == m.finest().chains);
  EXPECT_TRUE(full.report == m.report);
  EXPECT_EQ(full.finest().mesh.num_triangles(), m.finest().mesh.num_triangles());
}

}  // namespace
}  // namespace tnm

namespace tnm {
namespace {

// to_model sets the twins itself in linear time: they must be exactly build_twins'.
TEST(BuildFinestLevel, TwinsAreThoseOfBuildTwins) {
  const TerrainSamples t = test::scattered_terrain({0, 0, 500, 500}, 3000, 4);
  const auto nets = busy_scene({5, 5, 495, 495}, 3);
  const TNModel m = build_finest_level(t, nets, busy_rules(), "WKT");
  Mesh copy = m.finest().mesh;
  copy.build_twins();
  EXPECT_TRUE(std::equal(copy.twins().begin(), copy.twins().end(), m.finest().mesh.twins().begin()));
  std::size_t boundary = 0;
  for (const HalfEdgeId h : m.finest().mesh.twins()) boundary += h == kNone;
  EXPECT_GT(boundary, 3u);
}

}  // namespace
}  // namespace tnm
