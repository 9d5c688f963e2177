#include "partition/cut_polyline.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/synthetic.hpp"

namespace tnm {

TEST(CutPolyline, CrossingIsOnTheLineAndSharedByBothPieces) {
  const auto s = make_tiling({0, 0, 100, 100}, 50, std::nullopt);
  const std::vector<Vec3> line{{10, 10, 1}, {90, 20, 9}};
  const auto pieces = cut_polyline(s, line, false);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0].tile, (TileKey{0, 0}));
  EXPECT_EQ(pieces[1].tile, (TileKey{1, 0}));
  EXPECT_EQ(pieces[0].points.back(), pieces[1].points.front());
  EXPECT_EQ(pieces[0].points.back().x, 50.0);
  EXPECT_EQ(pieces[0].points.back().y, 15.0);
  EXPECT_EQ(pieces[0].points.back().z, 5.0);
  EXPECT_TRUE(pieces[0].ends_at_border);
  EXPECT_TRUE(pieces[1].starts_at_border);
  EXPECT_FALSE(pieces[0].starts_at_border);
}

TEST(CutPolyline, ExactCrossingIsRoundedToNearest) {
  // y at x = 1/3-way: exact value 1/3 is not a double; the result is the nearest one.
  const Vec2 p = cross_vertical({0, 0}, {3, 1}, 1);
  EXPECT_EQ(p.x, 1.0);
  EXPECT_EQ(p.y, 1.0 / 3.0);
}

TEST(CutPolyline, ThroughACornerGivesOneCrossingAtTheCorner) {
  const auto s = make_tiling({0, 0, 100, 100}, 50, std::nullopt);
  const std::vector<Vec3> line{{10, 10, 0}, {90, 90, 0}};
  const auto pieces = cut_polyline(s, line, false);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0].points.back(), (Vec3{50, 50, 0}));
  EXPECT_EQ(pieces[1].tile, (TileKey{1, 1}));
}

TEST(CutPolyline, RandomPolylinesPiecesStayInTheirTiles) {
  const auto s = make_tiling({0, 0, 300, 200}, 70, std::nullopt);
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    auto line = test::random_polyline({0, 0, 300, 200}, 60, seed);
    for (auto& p : line) p.z = 0;
    const bool closed = seed % 3 == 0;
    const auto pieces = cut_polyline(s, line, closed);
    ASSERT_FALSE(pieces.empty());
    std::size_t input_vertices = 0;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const auto& pc = pieces[i];
      const Box2 b = s.tile_box(pc.tile);
      for (const auto& p : pc.points) {
        EXPECT_TRUE(b.contains(p.x, p.y)) << "seed " << seed << " piece " << i;
      }
      for (std::size_t j = 0; j + 1 < pc.points.size(); ++j) {
        const double mx = 0.5 * (pc.points[j].x + pc.points[j + 1].x), my = 0.5 * (pc.points[j].y + pc.points[j + 1].y);
        EXPECT_EQ(s.tile_of(mx, my), pc.tile);
      }
      if (i + 1 < pieces.size()) EXPECT_EQ(pc.points.back(), pieces[i + 1].points.front());
      input_vertices += pc.points.size();
    }
    EXPECT_GE(input_vertices, line.size());
  }
}

TEST(CutPolyline, RingInsideOneTileStaysClosed) {
  const auto s = make_tiling({0, 0, 100, 100}, 50, std::nullopt);
  const std::vector<Vec3> ring{{10, 10, 0}, {20, 10, 0}, {20, 20, 0}};
  const auto pieces = cut_polyline(s, ring, true);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_TRUE(pieces[0].closed);
  EXPECT_EQ(pieces[0].points.size(), 3u);
}

}  // namespace tnm
