// River profiles: uphill steps reported, fixed by isotonic regression with lakes and
// bridges pinned, flow direction digitized or auto-detected.
#include "construct/river_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "construct_fixtures.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;

TerrainSamples terrain() { return test::grid_terrain(test::fractal_grid(31, 31, 10.0, 6)); }

// West to east, heights 10, 9, 12, 8, 7: one uphill step (9 -> 12).
std::vector<Vec3> bumpy_river() {
  return {{20.5, 150.5, 10}, {80.5, 150.5, 9}, {140.5, 150.5, 12}, {200.5, 150.5, 8}, {260.5, 150.5, 7}};
}

std::vector<double> heights(const TNModel& m, const std::vector<Vec3>& pts) {
  std::vector<double> z;
  for (const auto& p : pts) z.push_back(m.points[test::find_point(m, p.xy())].z);
  return z;
}

void expect_links_non_increasing(const TNModel& m, std::size_t network, bool reversed = false) {
  const LinkChains& lc = m.finest().chains[network];
  for (LinkId l = 0; l < lc.num_links(); ++l) {
    const auto c = lc.chain(l);
    for (std::size_t i = 0; i + 1 < c.size(); ++i) {
      const double up = m.points[c[reversed ? i + 1 : i]].z, down = m.points[c[reversed ? i : i + 1]].z;
      EXPECT_LE(down, up) << "link " << l << " at " << i;
    }
  }
}

TEST(RiverProfile, FixMakesTheProfileNonIncreasingWithLeastSquares) {
  const auto river = bumpy_river();
  const std::vector<NetworkData> nets = {make_network("rivers", NetworkClass::river, {river})};
  const TNModel m = build_finest_level(terrain(), nets, test::plain_rules(MonotoneRule::fix), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  EXPECT_EQ(m.report.river_violations, 1u);
  expect_links_non_increasing(m, 0);
  // PAV: 10, 9, 12 pool to 31/3; 8 and 7 stay.
  const auto z = heights(m, river);
  EXPECT_NEAR(z[0], 31.0 / 3, 1e-12);
  EXPECT_NEAR(z[1], 31.0 / 3, 1e-12);
  EXPECT_NEAR(z[2], 31.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(z[3], 8);
  EXPECT_DOUBLE_EQ(z[4], 7);
  EXPECT_EQ(m.report.river_fixed, 3u);
  EXPECT_NEAR(m.report.river_max_change, 12 - 31.0 / 3, 1e-12);
  ASSERT_EQ(m.report.warnings.size(), 1u);
  EXPECT_EQ(m.report.warnings[0], "river rivers feature 1: 1 uphill steps, max change 1.667 m");
}

TEST(RiverProfile, ReportOnlyLeavesHeights) {
  const auto river = bumpy_river();
  const std::vector<NetworkData> nets = {make_network("rivers", NetworkClass::river, {river})};
  const TNModel m = build_finest_level(terrain(), nets, test::plain_rules(MonotoneRule::report), "WKT");
  EXPECT_EQ(m.report.river_violations, 1u);
  EXPECT_EQ(m.report.river_fixed, 0u);
  const auto z = heights(m, river);
  for (std::size_t i = 0; i < river.size(); ++i) EXPECT_DOUBLE_EQ(z[i], river[i].z);
  const TNModel off = build_finest_level(terrain(), nets, test::plain_rules(MonotoneRule::off), "WKT");
  EXPECT_EQ(off.report.river_violations, 0u);
}

TEST(RiverProfile, AutoDetectFlowsTowardsTheLowerEnd) {
  auto river = bumpy_river();
  std::reverse(river.begin(), river.end());  // digitized upstream from the mouth
  const std::vector<NetworkData> nets = {make_network("rivers", NetworkClass::river, {river})};
  RulesSection rules = test::plain_rules(MonotoneRule::fix);
  rules.rivers_flow = FlowDirection::auto_detect;
  const TNModel m = build_finest_level(terrain(), nets, rules, "WKT");
  EXPECT_EQ(m.report.river_violations, 1u);
  expect_links_non_increasing(m, 0, /*reversed=*/true);
  // Digitized order taken as flow sees 3 uphill steps (7 -> 8 -> 12, 9 -> 10).
  rules.rivers_flow = FlowDirection::digitized;
  const TNModel d = build_finest_level(terrain(), nets, rules, "WKT");
  EXPECT_EQ(d.report.river_violations, 3u);
  expect_links_non_increasing(d, 0);
}

// A river that rises into a lake: the lake vertices are pinned, the upstream part is
// raised to the lake level, the lake stays flat.
TEST(RiverProfile, LakeVerticesArePinned) {
  const std::vector<Vec3> ring = {{120.5, 100.5, 15}, {200.5, 100.5, 15}, {200.5, 200.5, 15}, {120.5, 200.5, 15}};
  const std::vector<Vec3> river = {{20.5, 150.5, 14}, {70.5, 150.5, 12}, {160.5, 150.5, 99}, {260.5, 150.5, 5}};
  const std::vector<NetworkData> nets = {make_network("lakes", NetworkClass::lake, {ring}, true),
                                         make_network("rivers", NetworkClass::river, {river})};
  const TNModel m = build_finest_level(terrain(), nets, test::plain_rules(MonotoneRule::fix), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  EXPECT_GT(m.report.river_violations, 0u);
  expect_links_non_increasing(m, 1);
  const auto z = heights(m, river);
  EXPECT_DOUBLE_EQ(z[0], 15);  // raised to the lake level
  EXPECT_DOUBLE_EQ(z[1], 15);
  EXPECT_DOUBLE_EQ(z[2], 15);  // inside the lake
  EXPECT_DOUBLE_EQ(z[3], 5);
  for (const auto& q : ring) EXPECT_DOUBLE_EQ(m.points[test::find_point(m, q.xy())].z, 15);
}

// Two tributaries joining: after the fix every link of the network is non-increasing,
// including across the junction.
TEST(RiverProfile, SharedVerticesAreConsistentAcrossLinks) {
  const std::vector<Vec3> main_river = {{20.5, 150.5, 20}, {100.5, 150.5, 18}, {150.5, 150.5, 30},
                                        {200.5, 150.5, 10}, {280.5, 150.5, 4}};
  const std::vector<Vec3> trib = {{150.5, 280.5, 25}, {150.5, 200.5, 3}, {150.5, 150.5, 30}};
  const std::vector<NetworkData> nets = {make_network("rivers", NetworkClass::river, {main_river, trib})};
  const TNModel m = build_finest_level(terrain(), nets, test::plain_rules(MonotoneRule::fix), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  EXPECT_EQ(m.networks[0].links.size(), 3u);
  expect_links_non_increasing(m, 0);
  EXPECT_GT(m.report.river_fixed, 0u);
}

TEST(RiverProfile, BridgeVertexIsPinned) {
  const std::vector<Vec3> river = {{20.5, 150.5, 10}, {150.5, 150.5, 12}, {280.5, 150.5, 2}};
  const std::vector<Vec3> road = {{100.5, 20.5, 50}, {100.5, 280.5, 50}};  // crosses the river at x = 100.5
  const std::vector<NetworkData> nets = {make_network("roads", NetworkClass::road, {road}),
                                         make_network("rivers", NetworkClass::river, {river})};
  RulesSection rules = test::plain_rules(MonotoneRule::fix);
  rules.bridges = {{NetworkClass::road, NetworkClass::river}};
  const TNModel m = build_finest_level(terrain(), nets, rules, "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  ASSERT_EQ(m.bridges.size(), 1u);
  // The crossing's interpolated river z (10 + 80/130 * 2) is pinned; downstream is lowered to it.
  const double water = 10 + 80.0 / 130 * 2;
  EXPECT_NEAR(m.points[m.bridges[0].vertex].z, water, 1e-12);
  EXPECT_DOUBLE_EQ(m.bridges[0].water_z, m.points[m.bridges[0].vertex].z);
  expect_links_non_increasing(m, 1);
  // Upstream raised to the pinned crossing, the bump after it lowered to it.
  const auto z = heights(m, river);
  EXPECT_NEAR(z[0], water, 1e-12);
  EXPECT_NEAR(z[1], water, 1e-12);
  EXPECT_DOUBLE_EQ(z[2], 2);
  EXPECT_EQ(m.report.river_violations, 2u);
  const Node& deck = m.networks[0].nodes.at(m.bridges[0].upper_node);
  EXPECT_TRUE(deck.has_own_z);
  EXPECT_DOUBLE_EQ(deck.own_z, 50);
}

std::size_t warnings_starting(const ConstructionReport& report, const std::string& prefix) {
  std::size_t n = 0;
  for (const auto& w : report.warnings) n += w.rfind(prefix, 0) == 0;
  return n;
}

// On sequences: a confluence (4) that a pin upstream (1, 5 m) holds at 5 m, then a pin
// downstream at 6 m. No profile avoids the rise into the higher pin; it is left and
// reported.
TEST(RiverProfile, ARiseIntoAPinForcedThroughAConfluenceIsReported) {
  std::vector<Vec3> xyz(8);
  xyz[0].z = 20, xyz[1].z = 5, xyz[4].z = 7, xyz[7].z = 6, xyz[3].z = 30;
  const std::vector<RiverSequence> links{{{0, 1}, "a"}, {{1, 4}, "b"}, {{4, 7}, "c"}, {{3, 4}, "d"}};
  ConstructionReport report;
  fix_river_sequences(
      links, xyz, [](std::uint32_t v) { return v == 1 || v == 7; }, MonotoneRule::fix, &report);
  EXPECT_EQ(xyz[4].z, 5.0);  // held by the pin upstream
  EXPECT_EQ(xyz[1].z, 5.0);
  EXPECT_EQ(xyz[7].z, 6.0);
  EXPECT_EQ(warnings_starting(report, "c: rises from 5.000 to 6.000 m into a fixed height"), 1u);
}

// Between a pin at 5 m and a higher one at 8 m downstream no profile is monotone: the
// free vertices (bumps of 9 and 12 m) are held at 5 m, and the river rises once, into
// the higher pin, reported.
TEST(RiverProfile, ASpanBetweenRisingPinsIsHeldAtTheUpstreamPin) {
  std::vector<Vec3> xyz(5);
  xyz[0].z = 5, xyz[1].z = 9, xyz[2].z = 12, xyz[3].z = 8, xyz[4].z = 3;
  const std::vector<RiverSequence> links{{{0, 1, 2, 3, 4}, "r"}};
  ConstructionReport report;
  fix_river_sequences(
      links, xyz, [](std::uint32_t v) { return v == 0 || v == 3; }, MonotoneRule::fix, &report);
  EXPECT_EQ(xyz[1].z, 5.0);
  EXPECT_EQ(xyz[2].z, 5.0);
  EXPECT_EQ(xyz[3].z, 8.0);
  EXPECT_EQ(xyz[4].z, 3.0);
  EXPECT_EQ(warnings_starting(report, "r: rises from 5.000 to 8.000 m between fixed heights"), 1u);
}

// A tributary whose free source (235 m) is below a lake (238 m) that the main river
// enters downstream of the confluence: the tributary's fit (237.5 m at the confluence)
// must not pull the confluence below the lake, which would force a rise into it. The
// confluence and the tributary are raised to the lake instead; nothing rises.
TEST(RiverProfile, ALowTributaryDoesNotPullAConfluenceBelowALakeDownstream) {
  std::vector<Vec3> xyz(4);
  xyz[0].z = 250, xyz[1].z = 240, xyz[2].z = 238, xyz[3].z = 235;
  const std::vector<RiverSequence> links{{{0, 1, 2}, "main"}, {{3, 1}, "tributary"}};
  ConstructionReport report;
  fix_river_sequences(
      links, xyz, [](std::uint32_t v) { return v == 2; }, MonotoneRule::fix, &report);
  EXPECT_EQ(xyz[0].z, 250.0);
  EXPECT_EQ(xyz[1].z, 238.0);
  EXPECT_EQ(xyz[2].z, 238.0);
  EXPECT_EQ(xyz[3].z, 238.0);
  EXPECT_EQ(warnings_starting(report, "main: rises"), 0u);
  EXPECT_EQ(warnings_starting(report, "tributary: rises"), 0u);
}

// A span held between rising pins on one link (5 m, then 8 m) where another link brings
// a lower pin (3 m) into the span: the held vertex takes the lowest pin upstream of it,
// so the river does not rise at the free vertex either; it rises once, into 8 m.
TEST(RiverProfile, AHeldVertexTakesTheLowestPinUpstreamOfIt) {
  std::vector<Vec3> xyz(5);
  xyz[0].z = 5, xyz[1].z = 9, xyz[2].z = 8, xyz[3].z = 3, xyz[4].z = 4;
  const std::vector<RiverSequence> links{{{0, 1, 2}, "a"}, {{3, 4, 1}, "b"}};
  ConstructionReport report;
  fix_river_sequences(
      links, xyz, [](std::uint32_t v) { return v == 0 || v == 2 || v == 3; }, MonotoneRule::fix, &report);
  EXPECT_EQ(xyz[1].z, 3.0);
  EXPECT_EQ(xyz[4].z, 3.0);
  for (const auto& seq : {std::vector<std::uint32_t>{0, 1}, {3, 4, 1}})
    for (std::size_t i = 0; i + 1 < seq.size(); ++i) EXPECT_LE(xyz[seq[i + 1]].z, xyz[seq[i]].z);
}

}  // namespace
}  // namespace tnm
