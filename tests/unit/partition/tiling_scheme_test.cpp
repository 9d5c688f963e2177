#include "partition/tiling_scheme.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "partition/border_key.hpp"

namespace tnm {

TEST(TilingScheme, OneTileWhenSizeIsZero) {
  const auto s = make_tiling({0, 0, 100, 50}, 0, std::nullopt);
  EXPECT_EQ(s.num_tiles(), 1u);
  EXPECT_EQ(s.tile_box({0, 0}), (Box2{0, 0, 100, 50}));
}

// A tile edge so small that the tiles could not be counted (1e-300 m: the count
// overflowed and became one tile) is a config error naming the key.
TEST(TilingScheme, AbsurdlySmallTilesAreAConfigError) {
  try {
    make_tiling({0, 0, 100, 50}, 1e-300, std::nullopt);
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tiling.tile_size 1e-300"), std::string::npos) << e.what();
  }
  EXPECT_EQ(make_tiling({0, 0, 100, 50}, 0.05, std::nullopt).num_tiles(), 2000u * 1000u);
}

TEST(TilingScheme, HalfOpenOwnershipAndSharedLines) {
  const auto s = make_tiling({0, 0, 100, 70}, 30, std::nullopt);
  EXPECT_EQ(s.cols, 4);
  EXPECT_EQ(s.rows, 3);
  EXPECT_EQ(s.tile_of(30, 10), (TileKey{1, 0}));   // on the line: the east tile
  EXPECT_EQ(s.tile_of(29.999, 10), (TileKey{0, 0}));
  EXPECT_EQ(s.tile_of(100, 70), (TileKey{3, 2}));  // the domain's far corner: the last tile
  EXPECT_EQ(s.tile_of(-5, -5), (TileKey{0, 0}));   // clamped
  // Neighbours share their border coordinates bit for bit.
  for (int c = 0; c + 1 < s.cols; ++c)
    EXPECT_EQ(s.tile_box({c, 0}).max_x, s.tile_box({c + 1, 0}).min_x);
  EXPECT_EQ(s.tile_box({3, 2}).max_x, 100);
  EXPECT_EQ(s.tile_box({3, 2}).max_y, 70);
}

TEST(TilingScheme, SnapsToRasterPosts) {
  PostLattice posts{1000.5, 2000.5, 3, 4, 101, 51};
  const auto s = make_tiling({0, 0, 1, 1}, 100, posts);
  EXPECT_EQ(s.x0, 1000.5);
  EXPECT_EQ(s.size_x, 99);   // 33 posts of 3 m
  EXPECT_EQ(s.size_y, 100);  // 25 posts of 4 m
  EXPECT_EQ(s.x_end, 1000.5 + 300);
  EXPECT_EQ(s.cols, 4);      // 300 / 99 -> 4 (the last one thin)
  EXPECT_EQ(s.rows, 2);
}

TEST(BorderKey, EveryInteriorBorderHasTwoTilesAndEdgesOne) {
  const auto s = make_tiling({0, 0, 90, 60}, 30, std::nullopt);
  std::map<BorderKey, int> uses;
  for (const auto& t : s.tiles())
    for (const auto& b : tile_borders(t)) ++uses[b];
  EXPECT_EQ(uses.size(), all_borders(s).size());
  for (const auto& [b, n] : uses) {
    const bool edge = b.axis == BorderAxis::vertical ? (b.col == 0 || b.col == s.cols) : (b.row == 0 || b.row == s.rows);
    EXPECT_EQ(n, edge ? 1 : 2) << b.name();
  }
}

}  // namespace tnm
