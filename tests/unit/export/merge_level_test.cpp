#include "export/merge_level.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <numeric>

#include "core/error.hpp"
#include "export/check_watertight.hpp"
#include "export_test_util.hpp"
#include "model/checks.hpp"
#include "store/tile_file.hpp"
#include "support/synthetic.hpp"
#include "two_tiles.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;
using Edge = std::pair<std::uint32_t, std::uint32_t>;

// Uses of each undirected edge, counted directly from the triangles.
std::map<Edge, int> edge_uses(const LevelSurface& s) {
  std::map<Edge, int> uses;
  for (const auto& t : s.triangles)
    for (int i = 0; i < 3; ++i) ++uses[std::minmax(t[i], t[(i + 1) % 3])];
  return uses;
}

std::uint32_t index_of(const LevelSurface& s, const Vec3& p) {
  const auto it = std::find(s.vertices.begin(), s.vertices.end(), p);
  return it == s.vertices.end() ? kNone : static_cast<std::uint32_t>(it - s.vertices.begin());
}

bool on_line_x(const std::pair<Vec2, Vec2>& seg, double x) { return seg.first.x == x && seg.second.x == x; }

// Every boundary segment lies on one side of the box (both ends on it).
bool on_box_boundary(const std::pair<Vec2, Vec2>& seg, const Box2& b) {
  const auto& [p, q] = seg;
  return (p.x == b.min_x && q.x == b.min_x) || (p.x == b.max_x && q.x == b.max_x) ||
         (p.y == b.min_y && q.y == b.min_y) || (p.y == b.max_y && q.y == b.max_y);
}

const Box2 kTwoBox{test::kTwoX0, test::kTwoY0, test::kTwoX0 + 40, test::kTwoY0 + 20};
const double kBorderX = test::kTwoX0 + 20;

TEST(MergeLevel, TheFixtureTilesAreValidAndShareTheirBorderBitForBit) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  for (const TNModel* m : {&a, &b})
    for (std::size_t k = 0; k < 2; ++k)
      EXPECT_THAT(check_mesh(m->levels[k].mesh, m->points), ::testing::IsEmpty());
  for (int r = 0; r < 3; ++r) {
    const Vec3& pa = a.points[test::two_vertex(0, 2, r)];
    const Vec3& pb = b.points[test::two_vertex(1, 2, r)];
    using Bits = std::array<std::uint64_t, 3>;
    EXPECT_EQ(std::bit_cast<Bits>(pa), std::bit_cast<Bits>(pb));
    EXPECT_EQ(pa.x, kBorderX);
  }
  EXPECT_NE(test::two_vertex(0, 2, 1), test::two_vertex(1, 2, 1));  // different ids, same post
}

TEST(MergeLevel, AdjacentTilesWeldIntoOneWatertightMesh) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  const LevelSurface s = merge_level({&a, &b}, 1);
  EXPECT_EQ(s.level, 1);
  ASSERT_EQ(s.vertices.size(), 15u);  // 9 + 9 - 3 shared border posts
  ASSERT_EQ(s.triangles.size(), 16u);
  // Each merged vertex is one grid post, once.
  for (int gr = 0; gr < 3; ++gr)
    for (int gc = 0; gc < 5; ++gc) EXPECT_NE(index_of(s, test::two_post(gc, gr)), kNone) << gc << " " << gr;
  // The two edges on the shared line are used twice (once from each tile).
  const auto uses = edge_uses(s);
  const std::uint32_t p0 = index_of(s, test::two_post(2, 0)), p1 = index_of(s, test::two_post(2, 1)),
                      p2 = index_of(s, test::two_post(2, 2));
  EXPECT_EQ(uses.at(std::minmax(p0, p1)), 2);
  EXPECT_EQ(uses.at(std::minmax(p1, p2)), 2);
  for (const auto& [e, n] : uses) EXPECT_LE(n, 2);

  const WatertightReport rep = check_watertight(s);
  EXPECT_EQ(rep.non_manifold_edges, 0u);
  EXPECT_EQ(rep.misoriented_edges, 0u);
  EXPECT_EQ(rep.degenerate_triangles, 0u);
  EXPECT_EQ(rep.boundary_edges, 12u);  // 4 south + 4 north + 2 west + 2 east
  ASSERT_EQ(rep.boundary_segments.size(), 12u);
  for (const auto& seg : rep.boundary_segments) {
    EXPECT_TRUE(on_box_boundary(seg, kTwoBox));
    EXPECT_FALSE(on_line_x(seg, kBorderX)) << "a boundary edge on the shared border";
  }
  // Vertex order: tile 0_0's used vertices in its point order, then tile 1_0's new ones.
  for (VertexId v = 0; v < 9; ++v) EXPECT_EQ(s.vertices[v], a.points[v]);
}

TEST(MergeLevel, CoarseLevelDropsTheBorderMidpointInBothTilesAndStaysWatertight) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  const LevelSurface s = merge_level({&a, &b}, 0);
  ASSERT_EQ(s.vertices.size(), 6u);
  ASSERT_EQ(s.triangles.size(), 4u);
  EXPECT_EQ(index_of(s, test::two_post(2, 1)), kNone);
  const WatertightReport rep = check_watertight(s);
  EXPECT_EQ(rep.non_manifold_edges, 0u);
  EXPECT_EQ(rep.boundary_edges, 6u);
  for (const auto& seg : rep.boundary_segments) EXPECT_TRUE(on_box_boundary(seg, kTwoBox));
}

// The east tile's copy of border post (2, 1) moved by one ulp in one coordinate.
TNModel east_with_moved_border_post(int coordinate) {
  TNModel b = test::two_tile(1);
  Vec3& p = b.points[test::two_vertex(1, 2, 1)];
  double& c = coordinate == 0 ? p.x : coordinate == 1 ? p.y : p.z;
  c = std::nextafter(c, 1e300);
  return b;
}

TEST(MergeLevel, OneUlpOnABorderVertexIsACrackNotAWeld) {
  const TNModel a = test::two_tile(0);
  for (int coordinate : {0, 1, 2}) {
    SCOPED_TRACE("coordinate " + std::to_string(coordinate));
    const TNModel b = east_with_moved_border_post(coordinate);
    const LevelSurface s = merge_level({&a, &b}, 1);
    EXPECT_EQ(s.vertices.size(), 16u);  // the two copies are not welded
    const WatertightReport rep = check_watertight(s);
    EXPECT_EQ(rep.non_manifold_edges, 0u);
    EXPECT_EQ(rep.boundary_edges, 16u);
    std::size_t on_border = 0;
    for (const auto& seg : rep.boundary_segments) {
      // x moved: the east tile's two edges at (2, 1) leave the line by one ulp.
      const bool near = std::abs(seg.first.x - kBorderX) <= 1e-9 && std::abs(seg.second.x - kBorderX) <= 1e-9;
      if (near) {
        ++on_border;
      } else {
        EXPECT_TRUE(on_box_boundary(seg, kTwoBox));
      }
    }
    EXPECT_EQ(on_border, 4u) << "both tiles' two edges along the crack";
  }
  // The coarse level does not use the moved post: still watertight there.
  const TNModel b = east_with_moved_border_post(2);
  EXPECT_EQ(check_watertight(merge_level({&a, &b}, 0)).boundary_edges, 6u);
}

TEST(MergeLevel, SignedZerosAreDifferentCoordinates) {
  // The weld compares bit patterns: +0.0 and -0.0 do not weld (documented).
  TNModel a, b;
  for (TNModel* m : {&a, &b}) {
    Level lv;
    lv.mesh.add_triangle(0, 1, 2);
    m->levels = {lv};
  }
  a.points.add({0.0, 0.0, 1}, 0);
  a.points.add({1, 0.0, 1}, 0);
  a.points.add({0.0, 1, 1}, 0);
  b.points.add({1, 0.0, 1}, 0);
  b.points.add({1, 1, 1}, 0);
  b.points.add({-0.0, 1, 1}, 0);
  EXPECT_EQ(merge_level({&a, &b}, 0).vertices.size(), 5u);
  b.points[2].x = 0.0;
  EXPECT_EQ(merge_level({&a, &b}, 0).vertices.size(), 4u);
}

TEST(MergeLevel, OneTileIsItsLevelSurface) {
  const TNModel m = test::tiny_model();
  for (std::size_t k = 0; k < 2; ++k) {
    const LevelSurface merged = merge_level({&m}, k), single = level_surface(m, k);
    EXPECT_EQ(merged.level, single.level);
    EXPECT_EQ(merged.vertices, single.vertices);
    EXPECT_EQ(merged.triangles, single.triangles);
  }
}

TEST(MergeLevel, StreamingFromFilesEqualsInMemory) {
  const auto dir = std::filesystem::temp_directory_path() / ("tnm_merge_files_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  write_tile(dir / "0_0.tnt", a);
  write_tile(dir / "1_0.tnt", b);
  const ExportTiles files = tiles_from_files({dir / "0_0.tnt", dir / "1_0.tnt"});
  EXPECT_THAT(files.names, ::testing::ElementsAre("0_0", "1_0"));
  for (std::size_t k = 0; k < 2; ++k) {
    const LevelSurface x = merge_level(files, k), y = merge_level({&a, &b}, k);
    EXPECT_EQ(x.vertices, y.vertices);
    EXPECT_EQ(x.triangles, y.triangles);
  }
  // Only the visited tile is alive at a time: a source that counts live models.
  int live = 0, peak = 0;
  ExportTiles counting;
  counting.names = {"0_0", "1_0"};
  counting.visit = [&](std::size_t i, const std::function<void(const TNModel&)>& fn) {
    const TNModel m = read_tile(dir / (counting.names[i] + ".tnt"));
    peak = std::max(peak, ++live);
    fn(m);
    --live;
  };
  EXPECT_EQ(merge_level(counting, 1).vertices.size(), 15u);
  EXPECT_EQ(peak, 1);
  std::filesystem::remove_all(dir);
}

TEST(MergeLevel, TilesReadAheadArriveInOrderAndTheFirstBadOneThrows) {
  const auto dir = std::filesystem::temp_directory_path() / ("tnm_read_ahead_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> files;
  for (int i = 0; i < 12; ++i) {
    files.push_back(dir / (std::to_string(i) + "_0.tnt"));
    write_tile(files.back(), test::two_tile(i % 2));
  }
  for (const int threads : {1, 2, 4}) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      std::vector<std::size_t> seen;
      std::vector<std::size_t> points;
      tiles_from_files(files).for_each([&](std::size_t i, const TNModel& m) {
        seen.push_back(i);
        points.push_back(m.points.size());
      });
      ASSERT_EQ(seen.size(), files.size());
      for (std::size_t i = 0; i < seen.size(); ++i) {
        EXPECT_EQ(seen[i], i);
        EXPECT_EQ(points[i], test::two_tile(static_cast<int>(i % 2)).points.size());
      }
    });
  }
  // Tiles 5 and 9 are not tile files: 5 throws, after 0..4 were handed over.
  write_file_atomic(files[5], "not a tile");
  write_file_atomic(files[9], "not a tile either");
  for (const int threads : {1, 2, 4}) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      std::vector<std::size_t> seen;
      const std::string msg = test::error_of<RuntimeError>(
          [&] { tiles_from_files(files).for_each([&](std::size_t i, const TNModel&) { seen.push_back(i); }); });
      EXPECT_THAT(msg, ::testing::HasSubstr("5_0.tnt: not a tnm tile file")) << threads;
      EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 3, 4})) << threads;
    });
  }
  std::filesystem::remove_all(dir);
}

TEST(MergeLevel, Errors) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  EXPECT_EQ(test::error_of<ConfigError>([&] {
              merge_level(tiles_from_models({&a, &b}, {"0_0", "1_0"}), 2);
            }),
            "export: tile 0_0: level 2 does not exist (the tile has 2 levels, 0..1)");
  TNModel c = test::two_tile(1, false);
  EXPECT_EQ(test::error_of<ConfigError>([&] {
              merge_level(tiles_from_models({&a, &c}, {"0_0", "1_0"}), 1);
            }),
            "export: tile 1_0: level 1 does not exist (the tile has 1 levels, 0..0)");
  TNModel d = b;
  d.crs_wkt = "LOCAL_CS[\"other\"]";
  EXPECT_THAT(test::error_of<RuntimeError>([&] {
                merge_level(tiles_from_models({&a, &d}, {"0_0", "1_0"}), 1);
              }),
              HasSubstr("export: tile 1_0 has a different CRS than tile 0_0"));
  EXPECT_EQ(test::error_of<ConfigError>([&] { merge_level(std::vector<const TNModel*>{}, 0); }),
            "export: no tiles to merge");
  EXPECT_THAT(test::error_of<RuntimeError>([&] {
                tiles_from_models({&a, &b}, {"0_0"});
              }),
              HasSubstr("1 tile names for 2 tiles"));
}

// Property: a seeded fractal grid cut into kc x kr tiles along shared post columns and
// rows (each tile numbering its posts in its own shuffled order) merges back into the
// whole grid, watertight, with boundary edges only on the grid's outline; moving one
// random border post of one tile by one ulp opens exactly that border.
TEST(MergeLevel, RandomGridsCutIntoTilesMergeBack) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Rng rng(seed);
    const int cols = 8 + static_cast<int>(rng.next() % 40), rows = 8 + static_cast<int>(rng.next() % 40);
    const int kc = 1 + static_cast<int>(rng.next() % 4), kr = 1 + static_cast<int>(rng.next() % 4);
    test::Grid g = test::fractal_grid(cols, rows, 2.5, seed);
    g.x0 = 400000.5;
    g.y0 = 5600000.25;
    // Tile lines at post columns / rows: tile (i, j) spans [cx[i], cx[i+1]] x [cy[j], cy[j+1]].
    const auto cuts = [&](int n, int k) {
      std::vector<int> c = {0};
      for (int i = 1; i < k; ++i) c.push_back(i * (n - 1) / k);
      c.push_back(n - 1);
      c.erase(std::unique(c.begin(), c.end()), c.end());
      return c;
    };
    const auto cx = cuts(cols, kc), cy = cuts(rows, kr);
    std::vector<TNModel> tiles;
    std::size_t triangles = 0;
    for (std::size_t j = 0; j + 1 < cy.size(); ++j)
      for (std::size_t i = 0; i + 1 < cx.size(); ++i) {
        const int w = cx[i + 1] - cx[i] + 1, h = cy[j + 1] - cy[j] + 1;
        std::vector<VertexId> order(static_cast<std::size_t>(w) * h);
        std::iota(order.begin(), order.end(), 0);
        for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[rng.next() % k]);
        TNModel m;
        std::vector<Vec3> pts(order.size());
        for (int r = 0; r < h; ++r)
          for (int c = 0; c < w; ++c) pts[order[r * w + c]] = g.post(cx[i] + c, cy[j] + r);
        for (const Vec3& p : pts) m.points.add(p, kPointTerrain);
        Level lv;
        for (int r = 0; r + 1 < h; ++r)
          for (int c = 0; c + 1 < w; ++c) {
            const VertexId p = order[r * w + c], q = order[r * w + c + 1], s = order[(r + 1) * w + c],
                           t = order[(r + 1) * w + c + 1];
            lv.mesh.add_triangle(p, q, t);
            lv.mesh.add_triangle(p, t, s);
          }
        triangles += lv.mesh.num_triangles();
        m.levels = {lv};
        tiles.push_back(std::move(m));
      }
    std::vector<const TNModel*> ptrs;
    for (const auto& t : tiles) ptrs.push_back(&t);
    const LevelSurface s = merge_level(ptrs, 0);
    EXPECT_EQ(s.vertices.size(), static_cast<std::size_t>(cols) * rows);
    EXPECT_EQ(s.triangles.size(), triangles);
    const Box2 box{g.x0, g.y0, g.post(cols - 1, 0).x, g.post(0, rows - 1).y};
    WatertightReport rep = check_watertight(s);
    EXPECT_EQ(rep.non_manifold_edges, 0u);
    EXPECT_EQ(rep.misoriented_edges, 0u);
    EXPECT_EQ(rep.boundary_edges, 2u * (cols - 1) + 2u * (rows - 1));
    for (const auto& seg : rep.boundary_segments) ASSERT_TRUE(on_box_boundary(seg, box));

    // A crack: one tile's copy of a post on an interior tile line, moved by one ulp in z.
    if (cx.size() > 2) {
      const int line = cx[1 + rng.next() % (cx.size() - 2)];
      int r = 1 + static_cast<int>(rng.next() % (rows - 2));
      while (std::find(cy.begin(), cy.end(), r) != cy.end()) r = 1 + (r % (rows - 2));  // not a tile corner
      const Vec3 post = g.post(line, r);
      TNModel& victim = tiles[rng.next() % tiles.size()];
      bool moved = false;
      for (VertexId v = 0; v < victim.points.size() && !moved; ++v)
        if (victim.points[v] == post) {
          victim.points[v].z = std::nextafter(post.z, -1e300);
          moved = true;
        }
      rep = check_watertight(merge_level(ptrs, 0));
      if (moved) {
        EXPECT_GT(rep.boundary_edges, 2u * (cols - 1) + 2u * (rows - 1));
        std::size_t off_box = 0;
        for (const auto& seg : rep.boundary_segments)
          if (!on_box_boundary(seg, box)) {
            ++off_box;
            EXPECT_EQ(seg.first.x, post.x);  // on the cracked line
          }
        EXPECT_GE(off_box, 2u);
      }
    }
  }
}

TEST(MergeLevel, LargeMergeIsFast) {
  // 4 x 4 tiles of 200 x 200 posts (a 797 x 797 grid, 1.27 M triangles).
  const int n = 200, k = 4;
  const test::Grid g = test::fractal_grid(k * (n - 1) + 1, k * (n - 1) + 1, 1.0, 99);
  std::vector<TNModel> tiles;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      TNModel m;
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) m.points.add(g.post(i * (n - 1) + c, j * (n - 1) + r), kPointTerrain);
      Level lv;
      lv.mesh.reserve_triangles(2 * (n - 1) * (n - 1));
      for (int r = 0; r + 1 < n; ++r)
        for (int c = 0; c + 1 < n; ++c) {
          const VertexId a = r * n + c, b = a + 1, d = a + n, e = d + 1;
          lv.mesh.add_triangle(a, b, e);
          lv.mesh.add_triangle(a, e, d);
        }
      m.levels = {lv};
      tiles.push_back(std::move(m));
    }
  std::vector<const TNModel*> ptrs;
  for (const auto& t : tiles) ptrs.push_back(&t);
  // CPU time of this thread (the test machine may be shared), and wall time.
  const auto cpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu();
  const LevelSurface s = merge_level(ptrs, 0);
  const double c1 = cpu();
  const auto t1 = std::chrono::steady_clock::now();
  const WatertightReport rep = check_watertight(s);
  const double c2 = cpu();
  const auto t2 = std::chrono::steady_clock::now();
  const double merge_s = std::chrono::duration<double>(t1 - t0).count(),
               check_s = std::chrono::duration<double>(t2 - t1).count();
  std::printf(
      "[ measure  ] %zu tiles, %zu vertices, %zu triangles: merge %.3f s (cpu %.3f), check_watertight %.3f s "
      "(cpu %.3f)\n",
      tiles.size(), s.vertices.size(), s.triangles.size(), merge_s, c1 - c0, check_s, c2 - c1);
  EXPECT_EQ(s.vertices.size(), static_cast<std::size_t>(g.cols) * g.rows);
  EXPECT_EQ(rep.boundary_edges, 4u * (g.cols - 1));
  EXPECT_EQ(rep.non_manifold_edges, 0u);
  EXPECT_LT(merge_s + check_s, 10.0);
}

}  // namespace
}  // namespace tnm
