#include "export/check_watertight.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "export_test_util.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

using Seg = std::pair<Vec2, Vec2>;

LevelSurface surface(std::vector<Vec3> v, std::vector<std::array<std::uint32_t, 3>> t) {
  LevelSurface s;
  s.vertices = std::move(v);
  s.triangles = std::move(t);
  return s;
}

//  3-----2
//  | \ B |     A = 0 1 3, B = 1 2 3 (CCW): edge 1-3 used twice, 4 boundary edges
//  | A \ |     running counter-clockwise around the square.
//  0-----1
TEST(CheckWatertight, SquareOfTwoTriangles) {
  const auto s = surface({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 3}, {1, 2, 3}});
  const WatertightReport r = check_watertight(s);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.misoriented_edges, 0u);
  EXPECT_EQ(r.degenerate_triangles, 0u);
  EXPECT_EQ(r.boundary_edges, 4u);
  // Ordered by (smaller vertex, other): 0-1, 0-3, 1-2, 2-3; each in its CCW direction.
  EXPECT_THAT(r.boundary_segments, ::testing::ElementsAre(Seg{{0, 0}, {1, 0}}, Seg{{0, 1}, {0, 0}},
                                                          Seg{{1, 0}, {1, 1}}, Seg{{1, 1}, {0, 1}}));
}

//  Three triangles on edge 0-1 (a "book" of pages 2, 3 and 4), one page flipped.
TEST(CheckWatertight, NonManifoldMisorientedAndDegenerate) {
  const std::vector<Vec3> v = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0.5, 1}};
  WatertightReport r = check_watertight(surface(v, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  EXPECT_EQ(r.non_manifold_edges, 1u);
  // Two triangles using 0->1 in the same direction: misoriented, not a boundary.
  r = check_watertight(surface(v, {{0, 1, 2}, {0, 1, 3}}));
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.misoriented_edges, 1u);
  EXPECT_EQ(r.boundary_edges, 4u);
  // A triangle with a repeated vertex is counted and skipped.
  r = check_watertight(surface(v, {{0, 1, 2}, {2, 2, 3}}));
  EXPECT_EQ(r.degenerate_triangles, 1u);
  EXPECT_EQ(r.boundary_edges, 3u);
  EXPECT_EQ(check_watertight(LevelSurface{}).boundary_edges, 0u);
}

TEST(CheckWatertight, TinyModelLevelsAreClosedGridsWithTheirOutlineAsBoundary) {
  const TNModel m = test::tiny_model();
  const Box2 box{test::kTinyX0, test::kTinyY0, test::kTinyX0 + 40, test::kTinyY0 + 30};
  for (std::size_t k = 0; k < 2; ++k) {
    const WatertightReport r = check_watertight(level_surface(m, k));
    EXPECT_EQ(r.non_manifold_edges, 0u);
    EXPECT_EQ(r.misoriented_edges, 0u);
    // Level 1: 4 + 4 + 3 + 3 unit edges; level 0 drops 1 and 2 on the south edge.
    EXPECT_EQ(r.boundary_edges, k ? 14u : 12u);
    for (const auto& [a, b] : r.boundary_segments)
      EXPECT_TRUE((a.x == box.min_x && b.x == box.min_x) || (a.x == box.max_x && b.x == box.max_x) ||
                  (a.y == box.min_y && b.y == box.min_y) || (a.y == box.max_y && b.y == box.max_y));
  }
}

TEST(CheckWatertight, BadIndicesAreRefused) {
  EXPECT_THAT(test::error_of<RuntimeError>([] {
                check_watertight(surface({{0, 0, 0}}, {{0, 0, 5}}));
              }),
              ::testing::HasSubstr("check_watertight: triangle vertex 5 out of range (1 vertices)"));
}

}  // namespace
}  // namespace tnm
