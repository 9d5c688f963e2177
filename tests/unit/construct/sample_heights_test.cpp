// sample_heights: the certified local triangulation answers exactly like the full one.
#include "construct/sample_heights.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "construct/point_grid.hpp"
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

// The heights of queries well inside a window are those of the whole sample set bit
// for bit, whatever the window and whichever path answers: the network height sampler
// reads a window per block of queries, and a tile's answer must not change by a
// rounding when its blocks change.
void expect_window_independent(std::span<const Vec3> samples, const std::vector<Vec2>& queries, double margin,
                               int windows, std::uint64_t seed) {
  const std::vector<double> full = sample_heights(samples, queries, false);
  Box2 ext;
  for (const Vec3& p : samples) ext.expand(p.x, p.y);
  // The queries inside box, and their indices in `queries`.
  const auto queries_in = [&](const Box2& box, std::vector<Vec2>* q, std::vector<std::size_t>* idx) {
    for (std::size_t i = 0; i < queries.size(); ++i)
      if (box.contains(queries[i].x, queries[i].y)) {
        q->push_back(queries[i]);
        idx->push_back(i);
      }
  };
  test::Rng rng(seed);
  int answered = 0, certified_inner = 0, uncertified = 0;
  for (int k = 0; k < windows; ++k) {
    // A random window, and the queries at least `margin` inside it.
    const double w = ext.width() * rng.uniform(0.1, 0.5), h = ext.height() * rng.uniform(0.1, 0.5);
    const double x = rng.uniform(ext.min_x, ext.max_x - w), y = rng.uniform(ext.min_y, ext.max_y - h);
    const Box2 win{x, y, x + w, y + h};
    const Box2 inner = win.inflated(-margin);
    std::vector<Vec3> sub;
    for (const Vec3& p : samples)
      if (win.contains(p.x, p.y)) sub.push_back(p);
    std::vector<Vec2> q;
    std::vector<std::size_t> idx;
    queries_in(inner, &q, &idx);
    if (q.empty() || sub.size() < 3) continue;
    for (const bool local : {true, false}) {
      const std::vector<double> z = sample_heights(sub, q, local);
      for (std::size_t j = 0; j < q.size(); ++j)
        ASSERT_EQ(z[j], full[idx[j]]) << "window " << k << (local ? " local" : " full") << ", query ("
                                      << q[j].x << ", " << q[j].y << ")";
    }
    answered += static_cast<int>(q.size());
    // Window mode, over every query in the window (near its edge too): what it
    // certifies is the whole set's answer, and it certifies those well inside.
    std::vector<Vec2> all;
    std::vector<std::size_t> all_idx;
    queries_in(win, &all, &all_idx);
    for (const bool local : {true, false}) {
      std::vector<std::uint8_t> certified;
      const std::vector<double> z = sample_heights(sub, all, local, &win, &certified);
      ASSERT_EQ(certified.size(), all.size());
      for (std::size_t j = 0; j < all.size(); ++j) {
        if (certified[j]) {
          ASSERT_EQ(z[j], full[all_idx[j]])
              << "window " << k << ", certified query (" << all[j].x << ", " << all[j].y << ")";
        }
        certified_inner += certified[j] && inner.contains(all[j].x, all[j].y);
        uncertified += !certified[j];
      }
    }
  }
  EXPECT_GT(answered, 100);
  EXPECT_GT(certified_inner, 2 * answered * 9 / 10);  // nearly all, in both modes
  EXPECT_GT(uncertified, 0);                          // and not those at the window's edge
}

TEST(SampleHeights, WindowsAnswerLikeTheWholeSetBitForBit) {
  // A grid (four cocircular posts in every cell) and scattered points.
  const test::Grid g = test::fractal_grid(240, 180, 2.0, 12);
  expect_window_independent(g.posts(), polyline_queries({0, 0, 478, 358}, 21, 6, 150), 10.0, 12, 5);
  const Box2 box{0, 0, 1000, 1000};
  const TerrainSamples t = test::scattered_terrain(box, 30000, 8);
  expect_window_independent(t.points, polyline_queries(box, 41, 6, 150), 60.0, 12, 6);
}

// The grid of a few neighbourhoods is the full grid with only those cells filled: the
// same cells, the same points in them in the same order, the same regions.
TEST(PointGrid, NeighbourhoodsOnlyMatchTheFullGridThere) {
  test::Rng rng(31);
  std::vector<Vec3> pts;
  for (int i = 0; i < 5000; ++i) pts.push_back({rng.uniform(0, 500), rng.uniform(0, 300), 0});
  const std::vector<Vec2> near{{10, 10}, {250, 150}, {499, 299}, {-50, 100}};
  const int reach = 2;
  const PointGrid full(pts, 12), part(pts, 12, near, reach);
  ASSERT_EQ(part.cells_x(), full.cells_x());
  ASSERT_EQ(part.cells_y(), full.cells_y());
  EXPECT_EQ(part.cell(), full.cell());
  std::size_t listed = 0;
  for (int y = 0; y < full.cells_y(); ++y)
    for (int x = 0; x < full.cells_x(); ++x) {
      bool wanted = false;
      for (const Vec2& q : near)
        wanted |= std::abs(full.cell_x(q.x) - x) <= reach && std::abs(full.cell_y(q.y) - y) <= reach;
      std::vector<std::uint32_t> a, b;
      full.for_each_in_cells(x, x, y, y, [&](std::uint32_t i) { a.push_back(i); });
      part.for_each_in_cells(x, x, y, y, [&](std::uint32_t i) { b.push_back(i); });
      EXPECT_EQ(b, wanted ? a : std::vector<std::uint32_t>{}) << x << "," << y;
      listed += b.size();
      const Box2 ra = full.cells_region(x, x, y, y), rb = part.cells_region(x, x, y, y);
      EXPECT_TRUE(ra.min_x == rb.min_x && ra.max_x == rb.max_x && ra.min_y == rb.min_y &&
                  ra.max_y == rb.max_y);
    }
  EXPECT_GT(listed, 50u);
  EXPECT_LT(listed, pts.size() / 4);
}

}  // namespace
}  // namespace tnm
