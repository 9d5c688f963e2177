// The per-tile checks on tiny hand-built models, where every expected finding is known.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "model/checks.hpp"
#include "qa/qa_report.hpp"
#include "qa/river_courses.hpp"
#include "qa/tile_checks.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

// A 3 x 3 grid of points 10 m apart, v = 3r + c at (10c, 10r), z = 10; four cells split
// along "/" (edges a-(a+4)):
//
//   6---7---8
//   | / | / |
//   3---4---5
//   | / | / |
//   0---1---2
TNModel grid3() {
  TNModel m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.points.add({10.0 * c, 10.0 * r, 10.0}, kPointTerrain);
  Level lv;
  for (VertexId a : {0u, 1u, 3u, 4u}) {
    lv.mesh.add_triangle(a, a + 1, a + 4);
    lv.mesh.add_triangle(a, a + 4, a + 3);
  }
  lv.mesh.build_twins();
  m.levels.push_back(lv);
  m.points.set_level_sizes({9});
  return m;
}

// Adds a network with one link per chain; nodes at every chain end (and at `extra`).
void add_network(TNModel& m, const std::string& name, NetworkClass cls,
                 const std::vector<std::vector<VertexId>>& chains, const std::vector<VertexId>& extra = {}) {
  CurveNetwork net;
  net.name = name;
  net.cls = cls;
  auto node_at = [&](VertexId v) {
    for (const Node& n : net.nodes)
      if (n.vertex == v) return n.id;
    const NodeId id = static_cast<NodeId>(net.nodes.size());
    net.nodes.push_back({id, v, NodeKind::end});
    m.points.add_flags(v, kPointNode);
    return id;
  };
  LinkChains lc;
  for (const auto& c : chains) {
    const NodeId a = node_at(c.front()), b = node_at(c.back());
    net.links.push_back({static_cast<LinkId>(net.links.size()),
                         a,
                         b,
                         static_cast<std::int64_t>(100 + net.links.size()),
                         0,
                         {}});
    lc.add_chain(c);
    for (const VertexId v : c) m.points.add_flags(v, kPointNetwork);
  }
  for (const VertexId v : extra) node_at(v);
  for (Level& lv : m.levels) {
    test::mark_chain_edges(lv.mesh, lc, cls);
    lv.chains.push_back(lc);
  }
  m.networks.push_back(net);
}

std::vector<QaFinding> topology(const TNModel& m) {
  QaReport r;
  check_link_topology(m, "0_0", r);
  return r.findings.kept();
}

TEST(QaTopology, CleanNetworksHaveNoFindings) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 5}});
  add_network(m, "roads", NetworkClass::road, {{1, 4, 7}}, {4});      // crosses at a node of the road
  add_network(m, "lakes", NetworkClass::lake, {{0, 1, 2, 5, 4, 0}});  // a closed ring sharing edges
  for (const QaFinding& f : topology(m)) ADD_FAILURE() << f.check << ": " << f.message;
  QaReport r;
  check_link_topology(m, "0_0", r);
  ASSERT_EQ(r.networks.size(), 3u);
  EXPECT_EQ(r.networks[0].levels[0].links_present, 1u);
  EXPECT_EQ(r.networks[1].levels[0].nodes_present, 3u);
  EXPECT_TRUE(r.networks[2].equal_across_levels);
}

TEST(QaTopology, CrossingAtAVertexWithoutANode) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 5}});
  add_network(m, "paths", NetworkClass::other, {{1, 4, 7}});
  const auto fs = topology(m);
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_EQ(fs[0].check, "link_crossing");
  EXPECT_EQ(fs[0].tile, "0_0");
  EXPECT_EQ(fs[0].level, 0);
  EXPECT_DOUBLE_EQ(fs[0].x, 10);
  EXPECT_DOUBLE_EQ(fs[0].y, 10);
  EXPECT_EQ(fs[0].network, "rivers");
  EXPECT_EQ(fs[0].feature, 100);
}

TEST(QaTopology, TouchingOrRunningAlongIsNoCrossing) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 5}});
  add_network(m, "paths", NetworkClass::other, {{1, 4, 0}, {6, 3, 4, 8}});  // touches below; runs along 3-4
  for (const QaFinding& f : topology(m)) ADD_FAILURE() << f.check << ": " << f.message;
}

TEST(QaTopology, GeometricCrossingOfAChainThatIsNoEdgePath) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 5}});
  CurveNetwork paths;
  paths.name = "paths";
  paths.cls = NetworkClass::other;
  paths.nodes = {{0, 0, NodeKind::end}, {1, 7, NodeKind::end}};
  paths.links = {{0, 0, 1, 7, 0, {}}};
  m.networks.push_back(paths);
  LinkChains lc;
  lc.add_chain(std::vector<VertexId>{0, 7});  // (0,0) to (10,20): crosses 3-4 at (5, 10)
  m.levels[0].chains.push_back(lc);
  QaReport r;
  check_link_topology(m, "2_1", r);
  ASSERT_EQ(r.findings.count("link_crossing"), 1u);
  ASSERT_EQ(r.findings.count("link_edge_path"), 1u);
  for (const QaFinding& f : r.findings.kept()) {
    EXPECT_EQ(f.tile, "2_1");
    if (f.check != "link_crossing") continue;
    EXPECT_NEAR(f.x, 5, 1e-12);
    EXPECT_NEAR(f.y, 10, 1e-12);
  }
  EXPECT_EQ(r.crossings[0], 1u);
  EXPECT_EQ(r.not_edge_paths[0], 1u);
}

TEST(QaTopology, RevisitedVertexIsASelfIntersection) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 1, 0, 4, 5}});  // an edge path through 4 twice
  const auto fs = topology(m);
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_EQ(fs[0].check, "link_self_intersection");
  EXPECT_DOUBLE_EQ(fs[0].x, 10);
  EXPECT_DOUBLE_EQ(fs[0].y, 10);
  EXPECT_EQ(fs[0].link, 0);
}

TEST(QaTopology, MissingNodeVertexAtALevelIsALinkCountFinding) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 5}});
  // A coarser level without vertex 5: the node there is missing, the link broken.
  Level coarse;
  coarse.mesh.add_triangle(0, 1, 4);
  coarse.mesh.add_triangle(0, 4, 3);
  coarse.mesh.build_twins();
  LinkChains lc;
  lc.add_chain(std::vector<VertexId>{3, 4, 5});
  coarse.chains.push_back(lc);
  m.levels.insert(m.levels.begin(), coarse);
  QaReport r;
  check_link_topology(m, "0_0", r);
  EXPECT_EQ(r.findings.count("link_counts"), 1u);
  EXPECT_FALSE(r.networks[0].equal_across_levels);
  EXPECT_EQ(r.networks[0].levels[0].nodes_present, 1u);
  EXPECT_EQ(r.networks[0].levels[1].nodes_present, 2u);
}

QaReport hydrology(const TNModel& m, const QaRules& rules = {}) {
  QaReport r;
  LakeState lakes;
  check_hydrology(m, "0_0", rules, lakes, r);
  finish_lake_checks(lakes, r);
  return r;
}

TEST(QaHydrology, UphillStepFollowsTheFlowRule) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{3, 4, 5}});
  m.points[3].z = 8;
  m.points[4].z = 12;
  m.points[5].z = 10;
  // auto: downstream from the higher end (5, 10 m): 10 -> 12 rises 2 m at vertex 4.
  QaReport r = hydrology(m);
  ASSERT_EQ(r.findings.count("river_uphill"), 1u);
  QaFinding f = r.findings.kept().front();
  EXPECT_EQ(f.severity, QaSeverity::fail);
  EXPECT_DOUBLE_EQ(f.value, 2);
  EXPECT_DOUBLE_EQ(f.x, 10);
  EXPECT_EQ(r.hydrology.uphill_after[0], 1u);
  // digitized: 8 -> 12 rises 4 m; with monotone: report it is a warning.
  QaRules rules;
  rules.flow = "digitized";
  rules.monotone = "report";
  r = hydrology(m, rules);
  ASSERT_EQ(r.findings.count("river_uphill", QaSeverity::warn), 1u);
  EXPECT_DOUBLE_EQ(r.findings.kept().front().value, 4);
  EXPECT_FALSE(r.findings.any_fail());
  // Non-increasing downstream: nothing.
  m.points[4].z = 9;
  EXPECT_EQ(hydrology(m).findings.count("river_uphill"), 0u);
}

// A rise into a fixed height from a confluence that a lower fixed height upstream holds
// below it: no profile avoids it, so the construction leaves and reports it, and qa
// warns. Without the fixed height upstream the confluence could have been raised: a
// failure. Digitized flow, each chain one link: 0 -> 1 (fixed, 5 m) -> 4 -> 7 (fixed,
// 6 m), and 3 -> 4.
TEST(QaHydrology, ARiseIntoAFixedHeightForcedByALowerOneUpstreamWarns) {
  TNModel m = grid3();
  add_network(m, "rivers", NetworkClass::river, {{0, 1}, {1, 4}, {4, 7}, {3, 4}});
  m.points[0].z = 20, m.points[1].z = 5, m.points[4].z = 5, m.points[7].z = 6, m.points[3].z = 30;
  m.points.add_flags(1, kPointLake);
  m.points.add_flags(7, kPointLake);
  QaRules rules;
  rules.flow = "digitized";
  QaReport r = hydrology(m, rules);
  ASSERT_EQ(r.findings.count("river_uphill"), 1u);
  EXPECT_EQ(r.findings.count("river_uphill", QaSeverity::warn), 1u);
  m.points.set_flags(1, m.points.flags(1) & ~kPointLake);
  r = hydrology(m, rules);
  ASSERT_EQ(r.findings.count("river_uphill"), 1u);
  EXPECT_EQ(r.findings.count("river_uphill", QaSeverity::fail), 1u);
}

// A river cut by a tile border: each tile's piece is downhill from its own higher end,
// but the whole river, from its higher end (10 m, west), rises again east of the border.
TEST(QaHydrology, ARiverRisingAcrossTilesIsFoundByItsWholeCourse) {
  TNModel west = grid3(), east = grid3();
  for (VertexId v = 0; v < east.points.size(); ++v) east.points[v].x += 20;  // x 20..40, sharing x = 20
  add_network(west, "rivers", NetworkClass::river, {{3, 4, 5}});
  add_network(east, "rivers", NetworkClass::river, {{3, 4, 5}});
  west.points[3].z = 10, west.points[4].z = 8, west.points[5].z = 5;
  east.points[3].z = 5, east.points[4].z = 7, east.points[5].z = 9;
  EXPECT_EQ(hydrology(west).findings.count("river_uphill"), 0u);
  EXPECT_EQ(hydrology(east).findings.count("river_uphill"), 0u);
  const auto courses = [&] {
    QaReport out;
    out.levels.resize(1);
    RiverCourses c{QaRules{}};
    c.add_tile(west, "0_0");
    c.add_tile(east, "1_0");
    c.finish(out);
    return out;
  };
  const QaReport r = courses();
  ASSERT_EQ(r.findings.count("river_uphill"), 1u);
  const QaFinding f = r.findings.kept().front();
  EXPECT_EQ(f.severity, QaSeverity::fail);
  EXPECT_EQ(f.tile, "1_0");
  EXPECT_DOUBLE_EQ(f.value, 2);
  EXPECT_EQ(r.hydrology.uphill_links, 1u);
  // Downhill all the way east: nothing.
  east.points[4].z = 4, east.points[5].z = 3;
  EXPECT_EQ(courses().findings.count("river_uphill"), 0u);
}

TEST(QaHydrology, LakeShoreAndInteriorMustBeFlat) {
  TNModel m = grid3();
  add_network(m, "lakes", NetworkClass::lake, {{0, 1, 2, 5, 8, 7, 6, 3, 0}});
  m.points.add_flags(4, kPointLake);
  QaReport r = hydrology(m);
  EXPECT_EQ(r.findings.count("lake_flat"), 0u);
  EXPECT_EQ(r.hydrology.lake_regions, 1u);
  m.points[4].z = 12.5;  // a spike inside
  r = hydrology(m);
  ASSERT_EQ(r.findings.count("lake_flat"), 1u);
  EXPECT_DOUBLE_EQ(r.findings.kept()[0].x, 10);
  EXPECT_DOUBLE_EQ(r.findings.kept()[0].y, 10);
  EXPECT_DOUBLE_EQ(r.findings.kept()[0].value, 2.5);
  m.points[4].z = 10;
  m.points[7].z = 9;  // the shore dips
  r = hydrology(m);
  ASSERT_EQ(r.findings.count("lake_flat"), 1u);
  EXPECT_EQ(r.findings.kept()[0].network, "lakes");
  EXPECT_DOUBLE_EQ(r.findings.kept()[0].y, 20);
}

// A tile border vertex inside a lake off its level fails, unless a road of another tile
// runs through it (a causeway along the border: the road belongs to one tile, and the
// other has the vertex at the road's height without the road).
TEST(QaHydrology, ABorderVertexOffTheLevelIsACausewayOnlyOnARoad) {
  TNModel west = grid3();
  add_network(west, "lakes", NetworkClass::lake, {{0, 1, 2, 5, 8, 7, 6, 3, 0}});
  west.points.add_flags(4, kPointLake | kPointBorder);
  west.points[4].z = 12.5;
  const auto lake_flat = [](const std::vector<const TNModel*>& tiles) {
    QaReport r;
    LakeState lakes;
    for (std::size_t i = 0; i < tiles.size(); ++i)
      check_hydrology(*tiles[i], fmt::format("{}_0", i), {}, lakes, r);
    finish_lake_checks(lakes, r);
    return r.findings.count("lake_flat");
  };
  EXPECT_EQ(lake_flat({&west}), 1u);
  TNModel east = grid3();  // the road through the same position, in the other tile
  add_network(east, "roads", NetworkClass::road, {{1, 4, 7}});
  east.points.add_flags(4, kPointBorder);
  east.points[4].z = 12.5;
  EXPECT_EQ(lake_flat({&west, &east}), 0u);
  east.points[4].x += 1;  // elsewhere: no help
  EXPECT_EQ(lake_flat({&west, &east}), 1u);
}

// A lake with an island: the outer shore in one tile, the island's ring in another (a
// tile inside the lake). The island's region flagged as lake water and at the level
// passes every flatness check, but it lies outside the lake's water by the whole
// shores: lake_water fails. Unflagged (land) it passes.
TEST(QaHydrology, AnIslandSetToTheLakeLevelIsNotWater) {
  TNModel outer = grid3();  // shore: the square 0..20, its water sample at (10, 10)
  add_network(outer, "lakes", NetworkClass::lake, {{0, 1, 2, 5, 8, 7, 6, 3, 0}});
  outer.points.add_flags(4, kPointLake);
  TNModel island = grid3();  // the square 2..6
  for (VertexId v = 0; v < 9; ++v) {
    island.points[v].x = 2 + 0.2 * island.points[v].x;
    island.points[v].y = 2 + 0.2 * island.points[v].y;
  }
  add_network(island, "lakes", NetworkClass::lake, {{0, 1, 2, 5, 8, 7, 6, 3, 0}});
  const auto findings = [&](bool flooded) {
    TNModel isl = island;
    if (flooded) isl.points.add_flags(4, kPointLake);
    QaReport r;
    LakeState lakes;
    check_hydrology(outer, "0_0", {}, lakes, r);
    check_hydrology(isl, "1_0", {}, lakes, r);
    finish_lake_checks(lakes, r);
    return r;
  };
  const QaReport bad = findings(true);
  ASSERT_EQ(bad.findings.count("lake_water"), 1u);
  EXPECT_EQ(bad.findings.kept().front().tile, "1_0");
  EXPECT_DOUBLE_EQ(bad.findings.kept().front().x, 4);
  EXPECT_EQ(bad.findings.count("lake_flat"), 0u);
  EXPECT_EQ(bad.hydrology.water_tested, 2u);
  EXPECT_EQ(bad.hydrology.water_outside, 1u);
  EXPECT_EQ(bad.hydrology.water_undecided, 0u);
  EXPECT_EQ(findings(false).findings.count("lake_water"), 0u);
  // The outer shore alone (no island ring anywhere): the region is water.
  QaReport one = hydrology(outer);
  EXPECT_EQ(one.findings.count("lake_water"), 0u);
}

TEST(QaHydrology, BridgesAndCrossingsAtWaterLevel) {
  TNModel m = test::tiny_model();
  QaReport r = hydrology(m);
  EXPECT_EQ(r.hydrology.bridges_total, 1u);
  EXPECT_EQ(r.findings.count("bridge_heights"), 0u);
  EXPECT_EQ(r.findings.count("crossing_without_bridge"), 0u);
  m.bridges[0].deck_z = m.bridges[0].water_z - 1;  // deck under water, and not the node's own z
  r = hydrology(m);
  EXPECT_EQ(r.findings.count("bridge_heights"), 2u);
  m = test::tiny_model();
  m.bridges.clear();  // the same crossing without its bridge record
  r = hydrology(m);
  ASSERT_EQ(r.findings.count("crossing_without_bridge"), 1u);
  QaFinding f;
  for (const QaFinding& g : r.findings.kept())
    if (g.check == "crossing_without_bridge") f = g;
  EXPECT_EQ(f.network, "roads");
  EXPECT_DOUBLE_EQ(f.x, test::kTinyX0 + 30);
  EXPECT_DOUBLE_EQ(f.y, test::kTinyY0 + 10);
}

TEST(QaLevels, ErrorsAgreeWithMeasureVerticalError) {
  const TNModel m = test::tiny_model();
  QaReport r;
  check_level_errors(m, "0_0", QaRules{}, r);
  ASSERT_EQ(r.levels.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const VerticalError e = measure_vertical_error(m.levels[k].mesh, m.points, m.points.points());
    EXPECT_NEAR(r.levels[k].max_error, e.max, 1e-12) << k;
    EXPECT_NEAR(r.levels[k].rmse, e.rmse, 1e-12) << k;
    EXPECT_EQ(r.levels[k].samples, e.count);
  }
  EXPECT_GT(r.levels[0].max_error, 0);
  EXPECT_EQ(r.levels[1].max_error, 0);
  EXPECT_EQ(r.levels[0].vertices, 16u);
  EXPECT_EQ(r.levels[1].vertices, 20u);
  std::uint64_t h = 0;
  for (auto c : r.levels[0].histogram.counts) h += c;
  EXPECT_EQ(h, 4u);  // the four samples that are not level-0 vertices
  EXPECT_EQ(r.findings.kept().size(), 0u);
  // A sample beyond the certified tolerance: one finding for the tile and level, at it.
  TNModel bad = m;
  bad.levels[0].tolerance = 0.1;
  QaReport rb;
  check_level_errors(bad, "3_4", QaRules{}, rb);
  ASSERT_EQ(rb.findings.count("max_error"), 1u);
  const QaFinding f = rb.findings.kept()[0];
  EXPECT_EQ(f.tile, "3_4");
  EXPECT_EQ(f.level, 0);
  EXPECT_DOUBLE_EQ(f.x, rb.levels[0].worst_x);
  EXPECT_NEAR(f.value, r.levels[0].max_error, 1e-12);
}

TEST(QaReport, StatusNamesTheFirstFailureInCheckOrder) {
  QaReport r;
  r.findings.add(QaFinding::warn("samples_skipped", "3 NaN samples"));
  finish_status(r);
  EXPECT_EQ(r.status, "PASS");
  r.findings.add(QaFinding::fail("border_match", "border V_1_0 level 0: ..."));
  r.findings.add(QaFinding::fail("lake_flat", "tile 0_0: lake ..."));
  finish_status(r);
  EXPECT_EQ(r.status, "FAIL");
  EXPECT_EQ(status_line(r), "FAIL: lake_flat: tile 0_0: lake ...");
  const auto j = to_json(r);
  EXPECT_EQ(j.begin().key(), "status");
  EXPECT_EQ(j["first_failure"]["check"], "lake_flat");
  // Kept findings are capped per check; counts are not.
  QaFindings few(2);
  for (int i = 0; i < 5; ++i) few.add(QaFinding::fail("river_uphill", "x"));
  EXPECT_EQ(few.kept().size(), 2u);
  EXPECT_EQ(few.count("river_uphill"), 5u);
}

}  // namespace
}  // namespace tnm
