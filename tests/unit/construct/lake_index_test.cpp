// LakeIndex: even-odd per lake with islands, points on rings are not inside.
#include "construct/lake_index.hpp"

#include <gtest/gtest.h>

#include "support/synthetic.hpp"

namespace tnm {
namespace {

//  y
//  10 +----------------+        lake 0: outer square 0..10 with an island 4..6
//     |    +----+      |        lake 1: square 20..30 (separate)
//   6 |    | is |      |
//   4 |    +----+      |
//   0 +----------------+
//     0    4    6      10
std::vector<LakeRing> rings() {
  return {{{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, 0},
          {{{4, 4}, {4, 6}, {6, 6}, {6, 4}}, 0},
          {{{20, 0}, {30, 0}, {30, 10}, {20, 10}}, 1}};
}

TEST(LakeIndex, EvenOddWithIslandAndSeparateLakes) {
  const LakeIndex idx(rings());
  EXPECT_EQ(idx.lake_at({1, 1}), 0u);
  EXPECT_EQ(idx.lake_at({5, 5}), kNone);     // on the island
  EXPECT_EQ(idx.lake_at({3, 5}), 0u);        // left of the island, same row
  EXPECT_EQ(idx.lake_at({25, 5}), 1u);
  EXPECT_EQ(idx.lake_at({15, 5}), kNone);    // between the lakes
  EXPECT_EQ(idx.lake_at({-1, 5}), kNone);
}

// A lake of a random tiled job (seed 23) whose island was flooded: the post at
// (500605, 5000315) is on the island.
TEST(LakeIndex, AnIslandPostOfARandomJobIsNotInTheLake) {
  const std::vector<LakeRing> r{{{{500585.39390814066, 5000315.002942995},
                                  {500597.7525167623, 5000287.334345106},
                                  {500616.2904296947, 5000287.334345106},
                                  {500626.5892702127, 5000315.002942995},
                                  {500614.23066159105, 5000342.671540883},
                                  {500593.63298055506, 5000342.671540883}},
                                 0},
                                {{{500599.7765832952, 5000313.459630476},
                                  {500601.868852207, 5000320.485924735},
                                  {500607.0995244863, 5000320.485924735},
                                  {500610.2379278539, 5000313.459630476},
                                  {500607.6225917142, 5000306.433336219},
                                  {500602.9149866628, 5000306.433336219}},
                                 0}};
  const LakeIndex idx(r);
  EXPECT_EQ(idx.lake_at({500605, 5000315}), kNone);
  EXPECT_EQ(idx.lake_at({500595, 5000315}), 0u);
}

TEST(LakeIndex, BoundaryIsNotInside) {
  const LakeIndex idx(rings());
  for (Vec2 p : {Vec2{0, 5}, Vec2{10, 5}, Vec2{5, 0}, Vec2{5, 10}, Vec2{0, 0}, Vec2{10, 10}, Vec2{4, 5}, Vec2{5, 4},
                 Vec2{6, 6}, Vec2{20, 10}})
    EXPECT_EQ(idx.lake_at(p), kNone) << p.x << "," << p.y;
}

TEST(LakeIndex, MatchesBruteForceOnRandomPolygon) {
  // A star-shaped random polygon; compare with a plain crossing-number test.
  test::Rng rng(7);
  std::vector<Vec2> poly;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, r = rng.uniform(20, 50);
    poly.push_back({100 + r * std::cos(a), 100 + r * std::sin(a)});
  }
  const LakeIndex idx({{poly, 3}});
  auto brute = [&](Vec2 p) {
    bool in = false;
    for (int i = 0, j = n - 1; i < n; j = i++) {
      const Vec2 a = poly[i], b = poly[j];
      if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
    }
    return in;
  };
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec2 p{rng.uniform(40, 160), rng.uniform(40, 160)};
    const bool expect = brute(p);
    inside += expect;
    EXPECT_EQ(idx.lake_at(p), expect ? 3u : kNone) << p.x << "," << p.y;
  }
  EXPECT_GT(inside, 5000);
}

}  // namespace
}  // namespace tnm
