// Nodes and links: crossings, bridges, junctions, rings, border ends, heights at
// shared vertices.
#include "construct/topology.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "construct_fixtures.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;

TerrainSamples flat_grid() { return test::grid_terrain(test::fractal_grid(21, 21, 10.0, 3)); }

int count_kind(const CurveNetwork& n, NodeKind k) {
  return static_cast<int>(std::count_if(n.nodes.begin(), n.nodes.end(), [&](const Node& x) { return x.kind == k; }));
}

//            road (z 30 -> 50)
//   (20,100) ------------------ (180,100)
//                  |
//                  | river (z 10 at y=180 -> 2 at y=20), crossing at (100,100): river z 6, road z 40
//                  |
TEST(Topology, BridgeGivesNodesInBothNetworksAndARecord) {
  const std::vector<NetworkData> nets = {
      make_network("roads", NetworkClass::road, {{{20.5, 100.5, 30}, {180.5, 100.5, 50}}}),
      make_network("rivers", NetworkClass::river, {{{100.5, 180.5, 10}, {100.5, 20.5, 2}}})};
  RulesSection rules = test::plain_rules();
  rules.bridges = {{NetworkClass::road, NetworkClass::river}};
  const TNModel m = build_finest_level(flat_grid(), nets, rules, "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  ASSERT_EQ(m.bridges.size(), 1u);
  const Bridge& b = m.bridges[0];
  EXPECT_EQ(b.upper_network, 0u);
  EXPECT_EQ(b.lower_network, 1u);
  EXPECT_EQ(m.points[b.vertex].xy(), (Vec2{100.5, 100.5}));
  EXPECT_DOUBLE_EQ(m.points[b.vertex].z, 6.0);  // the river's z
  EXPECT_DOUBLE_EQ(b.water_z, 6.0);
  EXPECT_DOUBLE_EQ(b.deck_z, 40.0);
  const Node& up = m.networks[0].nodes.at(b.upper_node);
  const Node& low = m.networks[1].nodes.at(b.lower_node);
  EXPECT_EQ(up.kind, NodeKind::bridge);
  EXPECT_EQ(low.kind, NodeKind::bridge);
  EXPECT_EQ(up.vertex, b.vertex);
  EXPECT_EQ(low.vertex, b.vertex);
  EXPECT_TRUE(up.has_own_z);
  EXPECT_DOUBLE_EQ(up.own_z, 40.0);
  EXPECT_FALSE(low.has_own_z);
  EXPECT_TRUE(m.points.flags(b.vertex) & kPointNode);
  EXPECT_EQ(m.report.crossings, 2u);

  // The same crossing without the rule: crossing nodes, the river's z wins (priority).
  const TNModel plain = build_finest_level(flat_grid(), nets, test::plain_rules(), "WKT");
  EXPECT_TRUE(plain.bridges.empty());
  EXPECT_EQ(count_kind(plain.networks[0], NodeKind::crossing), 1);
  EXPECT_EQ(count_kind(plain.networks[1], NodeKind::crossing), 1);
  const VertexId v = test::find_point(plain, {100.5, 100.5});
  ASSERT_NE(v, kNone);
  EXPECT_DOUBLE_EQ(plain.points[v].z, 6.0);
}

// A saddle: the road runs over the crest (x), the river through the pass (y). Both are
// sampled at their ends only, so at the crossing the road's interpolated ground is far
// below the river's. A sampled deck is lifted to the water; a deck the input gives is
// kept as given (QA reports it below its water).
TEST(Topology, SampledDeckIsNeverBelowTheWater) {
  test::Grid g = test::fractal_grid(21, 21, 10.0, 3);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const double dx = c * g.spacing - 100, dy = r * g.spacing - 100;
      g.z[static_cast<std::size_t>(r) * g.cols + c] = 100 + (dy * dy - dx * dx) / 100;
    }
  const double nan = std::nan("");
  RulesSection rules = test::plain_rules();
  rules.bridges = {{NetworkClass::road, NetworkClass::river}};
  const auto river = make_network("rivers", NetworkClass::river, {{{100.5, 190.5, nan}, {100.5, 10.5, nan}}},
                                  false, ZSource::sample);
  {
    const std::vector<NetworkData> nets = {
        make_network("roads", NetworkClass::road, {{{10.5, 100.5, nan}, {190.5, 100.5, nan}}}, false,
                     ZSource::sample),
        river};
    const TNModel m = build_finest_level(test::grid_terrain(g), nets, rules, "WKT");
    ASSERT_EQ(test::model_problems(m), "");
    ASSERT_EQ(m.bridges.size(), 1u);
    const Bridge& b = m.bridges[0];
    EXPECT_GT(b.water_z, 150.0);  // the river's ends are high on the saddle
    EXPECT_DOUBLE_EQ(b.deck_z, b.water_z);
    EXPECT_DOUBLE_EQ(m.points[b.vertex].z, b.water_z);
    const Node& up = m.networks[0].nodes.at(b.upper_node);
    ASSERT_TRUE(up.has_own_z);
    EXPECT_DOUBLE_EQ(up.own_z, b.deck_z);
  }
  {
    // A deck given below the water (a ford or a tunnel drawn as a bridge) is the
    // input's, and is kept.
    const std::vector<NetworkData> nets = {
        make_network("roads", NetworkClass::road, {{{10.5, 100.5, 30}, {190.5, 100.5, 30}}}), river};
    const TNModel m = build_finest_level(test::grid_terrain(g), nets, rules, "WKT");
    ASSERT_EQ(m.bridges.size(), 1u);
    EXPECT_DOUBLE_EQ(m.bridges[0].deck_z, 30.0);
    EXPECT_GT(m.bridges[0].water_z, 150.0);
  }
}

// A tributary ending on the middle of a river segment, and a second river that
// continues the first at its end: junctions, links split there.
TEST(Topology, JunctionsSplitLinksWithinANetwork) {
  const std::vector<NetworkData> nets = {make_network(
      "rivers", NetworkClass::river,
      {{{20.5, 100.5, 10}, {180.5, 100.5, 2}},     // main river, west to east
       {{100.5, 180.5, 15}, {100.5, 100.5, 7}},    // tributary ending on the main segment
       {{180.5, 100.5, 2}, {190.5, 30.5, 1}}})};   // continuation from the main river's end
  const TNModel m = build_finest_level(flat_grid(), nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  const CurveNetwork& n = m.networks[0];
  EXPECT_EQ(count_kind(n, NodeKind::junction), 2);
  EXPECT_EQ(count_kind(n, NodeKind::end), 3);
  EXPECT_EQ(n.links.size(), 4u);  // main split in two, tributary, continuation
  EXPECT_EQ(m.report.junctions, 2u);
  EXPECT_EQ(m.report.crossings, 0u);
  // At the T the tributary's own input z (7) wins over the main river's interpolation (6).
  const VertexId t = test::find_point(m, {100.5, 100.5});
  ASSERT_NE(t, kNone);
  EXPECT_DOUBLE_EQ(m.points[t].z, 7.0);
  // Links keep feature ids, part index and attribute values.
  for (const Link& l : n.links) {
    EXPECT_EQ(l.values.size(), 1u);
    EXPECT_EQ(l.values[0], fmt::format("f{}", l.feature));
    EXPECT_EQ(l.part, 0u);
  }
  EXPECT_EQ(n.links[0].feature, 1);
  EXPECT_EQ(n.links[1].feature, 1);
  EXPECT_EQ(n.links[2].feature, 2);
  EXPECT_EQ(n.links[3].feature, 3);
}

TEST(Topology, RingWithoutNodeIsOneClosedLink) {
  const std::vector<NetworkData> nets = {make_network(
      "roads", NetworkClass::road, {{{50.5, 50.5, 1}, {150.5, 50.5, 2}, {150.5, 150.5, 3}, {50.5, 150.5, 4}}}, true)};
  const TNModel m = build_finest_level(flat_grid(), nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  const CurveNetwork& n = m.networks[0];
  ASSERT_EQ(n.links.size(), 1u);
  ASSERT_EQ(n.nodes.size(), 1u);
  EXPECT_EQ(n.nodes[0].kind, NodeKind::end);
  EXPECT_EQ(n.links[0].from, n.links[0].to);
  const auto c = m.finest().chains[0].chain(0);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c.front(), c.back());
  EXPECT_EQ(m.points[c.front()].xy(), (Vec2{50.5, 50.5}));
}

// A ring crossed by a line: the ring splits at the two crossings into two links.
TEST(Topology, RingCrossedByALineSplitsAtTheCrossings) {
  const std::vector<NetworkData> nets = {
      make_network("lakes", NetworkClass::lake, {{{50.5, 50.5, 5}, {150.5, 50.5, 5}, {150.5, 150.5, 5}, {50.5, 150.5, 5}}},
                   true),
      make_network("rivers", NetworkClass::river, {{{20.5, 100.5, 9}, {180.5, 100.5, 1}}})};
  const TNModel m = build_finest_level(flat_grid(), nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  EXPECT_EQ(m.networks[0].links.size(), 2u);
  EXPECT_EQ(m.networks[1].links.size(), 3u);
  EXPECT_EQ(count_kind(m.networks[0], NodeKind::crossing), 2);
  for (const Link& l : m.networks[0].links) EXPECT_NE(l.from, l.to);
  // The crossing vertices take the lake level (lake > river).
  for (const Node& node : m.networks[1].nodes) {
    if (node.kind == NodeKind::crossing) {
      EXPECT_DOUBLE_EQ(m.points[node.vertex].z, 5.0);
    }
  }
}

TEST(Topology, ClippedEndsAreBorderNodes) {
  NetworkData nd = make_network("roads", NetworkClass::road, {{{0, 100.5, 1}, {100.5, 100.5, 2}, {100.5, 200, 3}}});
  nd.layer.features[0].parts[0].clipped_start = true;
  const TNModel m = build_finest_level(flat_grid(), {nd}, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  const CurveNetwork& n = m.networks[0];
  ASSERT_EQ(n.nodes.size(), 2u);
  EXPECT_EQ(n.nodes[0].kind, NodeKind::border);
  EXPECT_EQ(n.nodes[1].kind, NodeKind::end);
}

// Node and link ids are dense and follow (network, fid, part, position).
TEST(Topology, IdsAreDenseAndOrdered) {
  const std::vector<NetworkData> nets = {
      make_network("roads", NetworkClass::road,
                   {{{10.5, 10.5, 1}, {190.5, 190.5, 1}}, {{10.5, 190.5, 1}, {190.5, 10.5, 1}}})};
  const TNModel m = build_finest_level(flat_grid(), nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  const CurveNetwork& n = m.networks[0];
  for (std::size_t i = 0; i < n.nodes.size(); ++i) EXPECT_EQ(n.nodes[i].id, i);
  for (std::size_t i = 0; i < n.links.size(); ++i) EXPECT_EQ(n.links[i].id, i);
  ASSERT_EQ(n.links.size(), 4u);
  EXPECT_EQ(n.nodes.size(), 5u);
  // Walking fid 1 from its start: its start node, then the crossing, then its end.
  EXPECT_EQ(n.links[0].from, 0u);
  EXPECT_EQ(n.links[0].to, 1u);
  EXPECT_EQ(n.links[1].from, 1u);
  EXPECT_EQ(n.links[1].to, 2u);
  EXPECT_EQ(n.nodes[1].kind, NodeKind::junction);
  EXPECT_EQ(m.points[n.nodes[1].vertex].xy(), (Vec2{100.5, 100.5}));
}

}  // namespace
}  // namespace tnm
