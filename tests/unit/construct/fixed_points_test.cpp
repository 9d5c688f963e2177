// build_finest_level with TerrainSamples::point_flags, as a tile of a tiled job sees its
// input: a raster sub-grid, border and corner points appended after the posts (on lines
// outside the outer posts, or exactly on them), locked points, networks near them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "construct/build_finest_level.hpp"
#include "construct_fixtures.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using test::make_network;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Fixed {
  Vec3 p;
  std::uint8_t flags;
};

struct TileScene {
  TerrainSamples terrain;  // with grid info
  std::vector<Fixed> fixed;
  std::vector<NetworkData> networks;
  Vec3 road_end;   // a road piece ends exactly on this border point
  Vec2 in_lake;    // a locked point inside the lake
  Vec2 near_river; // a locked point 1 m from the river
};

double smooth(double x, double y) { return 50 + 0.1 * x + 0.05 * y + 5 * std::sin(x / 40) * std::cos(y / 30); }

// A 30 x 30 post sub-grid (spacing 10, posts 0..290). border_at_posts: the east and
// north borders run exactly through the outer posts (x = 290, y = 290; border points
// duplicate posts there), else all four borders lie 5 m outside the posts.
// drop_column0: the posts of column 0 are outside the tile (post_index kNone).
TileScene tile_scene(bool border_at_posts, bool drop_column0) {
  TileScene s;
  const test::Grid g = test::fractal_grid(30, 30, 10.0, 5);
  TerrainSamples& t = s.terrain;
  t.grid_cols = g.cols;
  t.grid_rows = g.rows;
  t.post_index.assign(static_cast<std::size_t>(g.cols) * g.rows, kNone);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      if (drop_column0 && c == 0) continue;
      t.post_index[static_cast<std::size_t>(r) * g.cols + c] = static_cast<std::uint32_t>(t.points.size());
      t.points.push_back(g.post(c, r));
    }
  t.point_flags.assign(t.points.size(), kPointTerrain);
  const double lo = -5, hi = border_at_posts ? 290 : 295;
  const double west = drop_column0 ? 5 : lo;
  auto add = [&](Vec3 p, std::uint8_t f) {
    s.fixed.push_back({p, f});
    t.points.push_back(p);
    t.point_flags.push_back(f);
  };
  // Border points every 7 m (and, on post lines, at every post too), corners.
  for (const double c : {west, hi})
    for (double y = lo + 7; y < hi; y += 7) add({c, y, smooth(c, y)}, kPointBorder);
  for (const double r : {lo, hi})
    for (double x = west + 7; x < hi; x += 7) add({x, r, smooth(x, r)}, kPointBorder);
  if (border_at_posts)
    for (int k = 1; k < 29; ++k) {
      const Vec3 e = g.post(29, k), n = g.post(k, 29);
      add({e.x, e.y, smooth(e.x, e.y)}, kPointBorder);
      if (!(drop_column0 && k == 0)) add({n.x, n.y, smooth(n.x, n.y)}, kPointBorder);
    }
  for (const double x : {west, hi})
    for (const double y : {lo, hi}) add({x, y, smooth(x, y)}, kPointBorder | kPointCorner);
  // A road piece that ends exactly on an east border point (already in the list).
  s.road_end = {hi, lo + 7 * 30, smooth(hi, lo + 7 * 30)};
  // Locked points: inside the lake, and 1 m from the river.
  s.in_lake = {123.4, 131.1};
  add({s.in_lake.x, s.in_lake.y, 77.0}, kPointLocked);
  s.near_river = {150, 51};
  add({s.near_river.x, s.near_river.y, 66.0}, kPointLocked);

  std::vector<Vec3> ring;
  for (int k = 0; k < 20; ++k)
    ring.push_back({130 + 25 * std::cos(k * M_PI / 10), 130 + 22 * std::sin(k * M_PI / 10), kNaN});
  s.networks = {make_network("rivers", NetworkClass::river, {{{50, 50, kNaN}, {250, 50, kNaN}}}, false, ZSource::sample),
                make_network("roads", NetworkClass::road,
                             {{{150, 200, kNaN}, s.road_end}, {{hi, lo + 7 * 15, 500.0}, {hi, lo + 7 * 23, 500.0}}},
                             false, ZSource::sample),
                make_network("lakes", NetworkClass::lake, {ring}, true, ZSource::sample)};
  Box2 box;
  for (const Vec3& p : t.points) box.expand(p.x, p.y);
  t.domain = {{box.min_x, box.min_y}, {box.max_x, box.min_y}, {box.max_x, box.max_y}, {box.min_x, box.max_y}};
  return s;
}

RulesSection tile_rules() {
  RulesSection r;
  r.snap = 3.0;
  r.lakes_drop_interior = true;
  r.rivers_monotone = MonotoneRule::fix;
  r.rivers_flow = FlowDirection::auto_detect;
  return r;
}

void check_fixed(const TileScene& s, const TNModel& m) {
  ASSERT_EQ(test::model_problems(m), "");
  for (const Fixed& f : s.fixed) {
    const std::uint32_t v = test::find_point(m, f.p.xy());
    ASSERT_NE(v, kNone) << "fixed point (" << f.p.x << ", " << f.p.y << ") lost";
    EXPECT_EQ(m.points.flags(v) & f.flags, f.flags) << "at (" << f.p.x << ", " << f.p.y << ")";
    // Own z kept, also under the road along the east border (z 500 there).
    if (f.p.xy() != s.in_lake) EXPECT_EQ(m.points[v].z, f.p.z) << "at (" << f.p.x << ", " << f.p.y << ")";
  }
  // Inside the lake (drop_interior): kept, at the lake level.
  const std::uint32_t lake_vertex = m.networks[2].nodes.at(0).vertex;
  const std::uint32_t in_lake = test::find_point(m, s.in_lake);
  ASSERT_NE(in_lake, kNone);
  EXPECT_EQ(m.points[in_lake].z, m.points[lake_vertex].z);
  EXPECT_TRUE(m.points.flags(in_lake) & kPointLake);
  EXPECT_GT(m.report.samples_lake_dropped, 0u);
  // Near the river: kept (snap dropped ordinary samples around it).
  EXPECT_NE(test::find_point(m, s.near_river), kNone);
  EXPECT_GT(m.report.samples_snapped, 0u);
  // The road's end on the border point: a border node there.
  const std::uint32_t end = test::find_point(m, s.road_end.xy());
  bool border_node = false;
  for (const Node& n : m.networks[1].nodes) border_node |= n.vertex == end && n.kind == NodeKind::border;
  EXPECT_TRUE(border_node);
  EXPECT_EQ(m.points[end].z, s.road_end.z);
  // The road along the border: ends are border nodes, its chain runs on border points.
  std::size_t border_nodes = 0;
  for (const Node& n : m.networks[1].nodes) border_nodes += n.kind == NodeKind::border;
  EXPECT_EQ(border_nodes, 3u);
}

// (x, y, z, flags) of every point, sorted.
std::vector<std::tuple<double, double, double, int>> point_set(const TNModel& m) {
  std::vector<std::tuple<double, double, double, int>> out;
  for (std::uint32_t v = 0; v < m.points.size(); ++v)
    out.emplace_back(m.points[v].x, m.points[v].y, m.points[v].z, m.points.flags(v));
  std::sort(out.begin(), out.end());
  return out;
}

class FixedPoints : public ::testing::TestWithParam<std::tuple<bool, bool>> {};

TEST_P(FixedPoints, KeptWithTheirFlagsWithAndWithoutGrid) {
  const auto [at_posts, drop_column0] = GetParam();
  const TileScene s = tile_scene(at_posts, drop_column0);
  const TNModel with_grid = build_finest_level(s.terrain, s.networks, tile_rules(), "");
  check_fixed(s, with_grid);
  TerrainSamples scattered = s.terrain;
  scattered.grid_cols = scattered.grid_rows = 0;
  scattered.post_index.clear();
  const TNModel without = build_finest_level(scattered, s.networks, tile_rules(), "");
  check_fixed(s, without);
  EXPECT_EQ(point_set(with_grid), point_set(without));
  EXPECT_EQ(with_grid.finest().mesh.num_triangles(), without.finest().mesh.num_triangles());
  if (at_posts) EXPECT_GT(with_grid.report.samples_duplicate, 0u);
  // Grid corners are not tile corners when point_flags is given: only the listed ones.
  std::size_t corners = 0;
  for (std::uint32_t v = 0; v < with_grid.points.size(); ++v) corners += (with_grid.points.flags(v) & kPointCorner) != 0;
  EXPECT_EQ(corners, 4u);
}

INSTANTIATE_TEST_SUITE_P(Tile, FixedPoints,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool()));

TEST(FixedPoints, DuplicateOfAFixedPointKeepsTheFixedOne) {
  TerrainSamples t = test::scattered_terrain({0, 0, 100, 100}, 200, 3);
  t.point_flags.assign(t.points.size(), 0);  // 0 = kPointTerrain
  const Vec3 twin = t.points[17];
  t.points.push_back({twin.x, twin.y, twin.z + 10});
  t.point_flags.push_back(kPointBorder);
  const TNModel m = build_finest_level(t, {}, test::plain_rules(), "");
  ASSERT_EQ(test::model_problems(m), "");
  const std::uint32_t v = test::find_point(m, twin.xy());
  ASSERT_NE(v, kNone);
  EXPECT_EQ(m.points[v].z, twin.z + 10);
  EXPECT_TRUE(m.points.flags(v) & kPointBorder);
  EXPECT_EQ(m.points.size(), 200u);
  EXPECT_EQ(m.report.samples_duplicate, 1u);
  for (std::uint32_t u = 0; u < m.points.size(); ++u)
    if (u != v) EXPECT_EQ(m.points.flags(u), kPointTerrain);
}

}  // namespace
}  // namespace tnm
