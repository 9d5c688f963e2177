// sample_heights: the certified local triangulation answers exactly like the full one.
#include "construct/sample_heights.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "construct_fixtures.hpp"

namespace tnm {
namespace {

void expect_same(std::span<const Vec3> samples, const std::vector<Vec2>& queries) {
  const std::vector<double> local = sample_heights(samples, queries, true);
  const std::vector<double> full = sample_heights(samples, queries, false);
  ASSERT_EQ(local.size(), full.size());
  for (std::size_t k = 0; k < queries.size(); ++k)
    EXPECT_NEAR(local[k], full[k], 1e-9 * (1 + std::abs(full[k]))) << "query " << k << " (" << queries[k].x << ", "
                                                                    << queries[k].y << ")";
}

std::vector<Vec2> polyline_queries(const Box2& box, std::uint32_t seed, int lines, int n) {
  std::vector<Vec2> q;
  for (int l = 0; l < lines; ++l)
    for (const Vec3& p : test::random_polyline(box, n, seed + l)) q.push_back(p.xy());
  return q;
}

TEST(SampleHeights, LocalMatchesFullOnScatteredPoints) {
  const Box2 box{0, 0, 1000, 1000};
  const TerrainSamples t = test::scattered_terrain(box, 40000, 3);
  // Inside, on the hull's outside (beyond the samples) and far away.
  std::vector<Vec2> q = polyline_queries(box.inflated(30), 9, 4, 60);
  q.push_back({-500, 500});
  q.push_back({1e6, -1e6});
  expect_same(t.points, q);
}

TEST(SampleHeights, LocalMatchesFullOnAGridWithCocircularPosts) {
  const test::Grid g = test::fractal_grid(300, 200, 2.0, 8);
  const std::vector<Vec3> posts = g.posts();
  std::vector<Vec2> q = polyline_queries({-3, -3, 601, 401}, 4, 5, 80);
  // Exactly at posts, on cell edges, at cell centres (four cocircular posts).
  for (int k = 0; k < 50; ++k) {
    q.push_back({2.0 * k + 1, 2.0 * (k % 7) + 1});
    q.push_back({2.0 * k, 2.0 * (k % 5)});
    q.push_back({2.0 * k + 1, 2.0 * (k % 3)});
  }
  expect_same(posts, q);
  // A post's own height comes back exactly.
  const std::vector<double> z = sample_heights(posts, std::vector<Vec2>{{20, 30}});
  EXPECT_EQ(z[0], g.at(10, 15));
}

TEST(SampleHeights, SparseQueriesOnClusteredData) {
  // Two dense clusters far apart: queries between them need the full triangulation.
  std::vector<Vec3> s;
  test::Rng rng(2);
  for (int i = 0; i < 20000; ++i) {
    const double cx = i % 2 ? 0 : 5000;
    s.push_back({cx + rng.uniform(0, 100), rng.uniform(0, 100), rng.uniform(0, 50)});
  }
  expect_same(s, {{2500, 50}, {50, 50}, {5050, 20}, {2500, 3000}, {-100, -100}});
}

}  // namespace
}  // namespace tnm
