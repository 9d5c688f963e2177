// Lakes: flat at one level, interior samples set or dropped, sampled level = lowest
// shore terrain, rivers through lakes at the lake level.
#include "construct/lakes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "construct_fixtures.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// An irregular lake ring (vertices off the posts) on a 10 m grid 0..300.
std::vector<Vec3> lake_ring(double z) {
  return {{80.5, 70.5, z}, {210.5, 60.5, z}, {240.5, 150.5, z}, {190.5, 230.5, z}, {100.5, 210.5, z}, {60.5, 140.5, z}};
}

bool inside_ring(const std::vector<Vec3>& r, Vec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
    if ((r[i].y > p.y) != (r[j].y > p.y) && p.x < (r[j].x - r[i].x) * (p.y - r[i].y) / (r[j].y - r[i].y) + r[i].x)
      in = !in;
  return in;
}

TEST(Lakes, LakeIsFlatAtItsLevel) {
  const test::Grid g = test::fractal_grid(31, 31, 10.0, 9);
  const TerrainSamples t = test::grid_terrain(g);
  const auto ring = lake_ring(42.0);
  const std::vector<NetworkData> nets = {make_network("lakes", NetworkClass::lake, {ring}, true, ZSource::attribute)};
  RulesSection rules = test::plain_rules();
  rules.snap = 1.0;
  const TNModel m = build_finest_level(t, nets, rules, "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  std::size_t interior = 0;
  for (VertexId v = 0; v < m.points.size(); ++v) {
    const Vec3 p = m.points[v];
    if (inside_ring(ring, p.xy()) || (m.points.flags(v) & kPointNetwork)) {
      EXPECT_DOUBLE_EQ(p.z, 42.0) << v;
      EXPECT_TRUE(m.points.flags(v) & kPointLake) << v;
      interior += (m.points.flags(v) & kPointTerrain) != 0;
    } else {
      EXPECT_FALSE(m.points.flags(v) & kPointLake) << v;
    }
  }
  EXPECT_GT(interior, 100u);
  EXPECT_EQ(m.report.samples_lake_set, interior);
  // Every triangle inside the lake is flat: all its vertices at the level.
  const Mesh& mesh = m.finest().mesh;
  for (TriangleId tr = 0; tr < mesh.num_triangles(); ++tr) {
    const Vec3 &a = m.points[mesh.vertex(tr, 0)], &b = m.points[mesh.vertex(tr, 1)], &c = m.points[mesh.vertex(tr, 2)];
    const Vec2 centre{(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3};
    if (inside_ring(ring, centre)) {
      EXPECT_DOUBLE_EQ(a.z, 42.0);
      EXPECT_DOUBLE_EQ(b.z, 42.0);
      EXPECT_DOUBLE_EQ(c.z, 42.0);
    }
  }
}

TEST(Lakes, DropInteriorRemovesInteriorSamples) {
  const test::Grid g = test::fractal_grid(31, 31, 10.0, 9);
  const TerrainSamples t = test::grid_terrain(g);
  const auto ring = lake_ring(42.0);
  const std::vector<NetworkData> nets = {make_network("lakes", NetworkClass::lake, {ring}, true, ZSource::attribute)};
  RulesSection rules = test::plain_rules();
  rules.lakes_drop_interior = true;
  const TNModel m = build_finest_level(t, nets, rules, "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  std::size_t expected = 0;
  for (const Vec3& p : t.points) expected += inside_ring(ring, p.xy());
  EXPECT_GT(expected, 100u);
  EXPECT_EQ(m.report.samples_lake_dropped, expected);
  EXPECT_EQ(m.report.samples_lake_set, 0u);
  for (VertexId v = 0; v < m.points.size(); ++v) {
    if (m.points.flags(v) & kPointTerrain) {
      EXPECT_FALSE(inside_ring(ring, m.points[v].xy())) << v;
    }
  }
  EXPECT_EQ(m.points.size(), t.points.size() - expected + ring.size());
}

TEST(Lakes, SampledLevelIsTheLowestShoreTerrainHeight) {
  const test::Grid g = test::fractal_grid(31, 31, 10.0, 4);
  const TerrainSamples t = test::grid_terrain(g);
  // Ring vertices on posts: the sampled height there is the post's height.
  const std::vector<std::pair<int, int>> posts = {{8, 7}, {21, 6}, {24, 15}, {19, 23}, {10, 21}, {6, 14}};
  std::vector<Vec3> ring;
  double lowest = std::numeric_limits<double>::infinity();
  for (auto [c, r] : posts) {
    ring.push_back({g.post(c, r).x, g.post(c, r).y, kNaN});
    lowest = std::min(lowest, g.at(c, r));
  }
  const std::vector<NetworkData> nets = {make_network("lakes", NetworkClass::lake, {ring}, true, ZSource::sample)};
  const TNModel m = build_finest_level(t, nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  for (const auto& q : ring) {
    const VertexId v = test::find_point(m, q.xy());
    ASSERT_NE(v, kNone);
    EXPECT_DOUBLE_EQ(m.points[v].z, lowest);
  }
  EXPECT_TRUE(m.report.warnings.empty());
}

TEST(Lakes, DifferingRingHeightsUseTheMinimumWithAWarning) {
  const TerrainSamples t = test::grid_terrain(test::fractal_grid(31, 31, 10.0, 4));
  auto ring = lake_ring(40.0);
  ring[2].z = 38.5;
  ring[4].z = 41.0;
  const std::vector<NetworkData> nets = {make_network("lakes", NetworkClass::lake, {ring}, true, ZSource::geometry)};
  const TNModel m = build_finest_level(t, nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  for (const auto& q : ring) EXPECT_DOUBLE_EQ(m.points[test::find_point(m, q.xy())].z, 38.5);
  ASSERT_EQ(m.report.warnings.size(), 1u);
  EXPECT_NE(m.report.warnings[0].find("using the minimum 38.500"), std::string::npos) << m.report.warnings[0];
}

// A river running through the lake: its vertices inside and its crossings with the
// shore are at the lake level; outside it keeps its heights.
TEST(Lakes, RiverThroughLakeIsAtTheLakeLevel) {
  const TerrainSamples t = test::grid_terrain(test::fractal_grid(31, 31, 10.0, 4));
  const auto ring = lake_ring(30.0);
  const std::vector<Vec3> river = {{20.5, 140.5, 60}, {100.5, 141.5, 45}, {150.5, 139.5, 40}, {200.5, 141.5, 35},
                                   {290.5, 140.5, 20}};
  const std::vector<NetworkData> nets = {
      make_network("lakes", NetworkClass::lake, {ring}, true, ZSource::attribute),
      make_network("rivers", NetworkClass::river, {river}, false, ZSource::geometry)};
  const TNModel m = build_finest_level(t, nets, test::plain_rules(), "WKT");
  ASSERT_EQ(test::model_problems(m), "");
  for (std::size_t i = 0; i < river.size(); ++i) {
    const VertexId v = test::find_point(m, river[i].xy());
    ASSERT_NE(v, kNone);
    EXPECT_DOUBLE_EQ(m.points[v].z, inside_ring(ring, river[i].xy()) ? 30.0 : river[i].z) << i;
  }
  int crossings = 0;
  for (const Node& n : m.networks[1].nodes)
    if (n.kind == NodeKind::crossing) {
      ++crossings;
      EXPECT_DOUBLE_EQ(m.points[n.vertex].z, 30.0);
      EXPECT_TRUE(m.points.flags(n.vertex) & kPointLake);
    }
  EXPECT_EQ(crossings, 2);
}

}  // namespace
}  // namespace tnm
