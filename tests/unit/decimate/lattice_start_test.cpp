// lattice_start: the bulk coarsening of a raster's plain grid that the
// first level starts from. Checked from outside on its own (a valid disk with the same
// outline, every post within eps, locked and link vertices kept, nothing done for a
// lattice that does not describe the mesh) and through build_levels (a certified
// hierarchy of about the greedy collapses' size).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "decimate/build_levels.hpp"
#include "decimate/decimator.hpp"
#include "decimate/lattice_start.hpp"
#include "model/checks.hpp"
#include "support/synthetic.hpp"
#include "unit/decimate/test_models.hpp"

namespace tnm {
namespace {

struct GridSpec {
  int cols = 97, rows = 81;
  std::uint32_t seed = 1;
  double spacing = 10, relief = 60;
  double rotate = 0;          // radians: the grid turned about its first post
  double bend = 0;            // a smooth, non-affine warp: x += bend * y^2 / extent
  bool union_jack = false;    // cells split along alternating diagonals, else all one way
  bool rows_down = false;     // lattice row 0 is the northern row (left-handed lattice)
  bool flat = false;          // every post at one height
};

struct Grid {
  PointStore points;
  Mesh mesh;
  LatticeVertices lattice;
  std::vector<std::uint8_t> locked;
};

Grid make_grid(const GridSpec& s) {
  Grid g;
  const test::Grid f = test::fractal_grid(s.cols, s.rows, s.spacing, s.seed, s.relief);
  const double extent = s.spacing * std::max(s.cols, s.rows);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      double x = c * s.spacing, y = r * s.spacing;
      x += s.bend * y * y / extent;
      const double xr = x * std::cos(s.rotate) - y * std::sin(s.rotate);
      const double yr = x * std::sin(s.rotate) + y * std::cos(s.rotate);
      const double z = s.flat ? 5.0 : f.z[static_cast<std::size_t>(r) * s.cols + c];
      g.points.add({xr, yr, z}, kPointTerrain);
    }
  auto id = [&](int c, int r) { return static_cast<VertexId>(r * s.cols + c); };
  for (int r = 0; r + 1 < s.rows; ++r)
    for (int c = 0; c + 1 < s.cols; ++c) {
      const VertexId a = id(c, r), b = id(c + 1, r), d = id(c, r + 1), e = id(c + 1, r + 1);
      if (!s.union_jack || (c + r) % 2 == 0) {
        g.mesh.add_triangle(a, b, e);
        g.mesh.add_triangle(a, e, d);
      } else {
        g.mesh.add_triangle(a, b, d);
        g.mesh.add_triangle(b, e, d);
      }
    }
  g.mesh.build_twins();
  g.lattice.cols = s.cols;
  g.lattice.rows = s.rows;
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) g.lattice.vertex.push_back(id(c, s.rows_down ? s.rows - 1 - r : r));
  g.locked.assign(g.points.size(), 0);
  for (const VertexId v : {id(0, 0), id(s.cols - 1, 0), id(0, s.rows - 1), id(s.cols - 1, s.rows - 1)})
    g.locked[v] = 1;
  return g;
}

std::set<std::pair<VertexId, VertexId>> outline(const Mesh& m) {
  std::set<std::pair<VertexId, VertexId>> e;
  for (HalfEdgeId h = 0; h < m.num_half_edges(); ++h)
    if (m.is_boundary(h)) e.insert({m.origin(h), m.dest(h)});
  return e;
}

std::set<std::pair<VertexId, VertexId>> undirected_edges(const Mesh& m) {
  std::set<std::pair<VertexId, VertexId>> e;
  for (HalfEdgeId h = 0; h < m.num_half_edges(); ++h)
    e.insert({std::min(m.origin(h), m.dest(h)), std::max(m.origin(h), m.dest(h))});
  return e;
}

// Runs the bulk start at (select_eps, eps) and checks the surface it leaves.
std::size_t check_start(const GridSpec& spec, double select_eps, double eps) {
  Grid g = make_grid(spec);
  const Mesh original = g.mesh;
  const std::vector<Vec3> samples(g.points.points().begin(), g.points.points().end());
  LatticeStart start = lattice_start(g.mesh, g.points.points(), g.lattice, g.locked, select_eps, eps);
  const std::size_t removed = start.removed;
  EXPECT_EQ(start.samples.size(), removed);
  EXPECT_EQ(start.counts.size(), start.mesh.num_triangles());
  Decimator dec(start.mesh, g.points.points(), {}, g.locked, shortest_edge2(g.mesh.origins(), g.points.points()));
  dec.set_samples(start.samples, start.counts);
  EXPECT_EQ(dec.live_vertices() + removed, samples.size());
  const Mesh m = dec.compact_mesh();
  EXPECT_EQ(m, start.mesh);
  EXPECT_EQ(check_mesh(m, g.points), std::vector<std::string>{});
  EXPECT_EQ(outline(m), outline(original));
  const VerticalError err = measure_vertical_error(m, g.points, samples);
  EXPECT_EQ(err.outside, 0u);
  EXPECT_LE(err.max, eps);
  for (VertexId v = 0; v < g.points.size(); ++v)
    if (g.locked[v]) {
      EXPECT_TRUE(dec.alive(v)) << v;
    }
  // The greedy level that follows keeps the certificate.
  const LevelOutcome out = dec.run_level(eps, 4 * eps, 0);
  const Mesh level = dec.compact_mesh();
  EXPECT_EQ(check_mesh(level, g.points), std::vector<std::string>{});
  const VerticalError after = measure_vertical_error(level, g.points, samples);
  EXPECT_EQ(after.outside, 0u);
  EXPECT_LE(after.max, eps);
  EXPECT_LE(out.max_error, eps);
  EXPECT_GE(out.max_error, after.max - 1e-9);
  return removed;
}

TEST(LatticeStart, CoarsensAPlainGridWithinEps) {
  for (const bool jack : {false, true}) {
    SCOPED_TRACE(jack ? "union-jack cells" : "cells split one way");
    GridSpec s;
    s.union_jack = jack;
    const std::size_t removed = check_start(s, 0.5, 1.0);
    EXPECT_GT(removed, static_cast<std::size_t>(s.cols) * s.rows / 5);
  }
}

TEST(LatticeStart, RandomGridsKeepTheCertificate) {
  for (std::uint32_t seed = 2; seed < 8; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    GridSpec s;
    s.seed = seed;
    s.cols = 40 + 23 * static_cast<int>(seed);
    s.rows = 150 - 11 * static_cast<int>(seed);
    s.spacing = 3.7 + seed;
    s.relief = 20.0 * seed;
    s.union_jack = seed % 2 == 0;
    EXPECT_GT(check_start(s, 0.25 * seed, 0.5 * seed), 0u);
  }
}

TEST(LatticeStart, WarpedAndTurnedGrids) {
  // A raster in another CRS than the working one: its posts are neither axis-parallel
  // nor evenly spaced. Every removed post must still lie in the triangle that holds it.
  for (const double bend : {0.0, 0.02, 0.2}) {
    SCOPED_TRACE("bend " + std::to_string(bend));
    GridSpec s;
    s.rotate = 0.31;
    s.bend = bend;
    s.spacing = 7.47;
    EXPECT_GT(check_start(s, 0.5, 1.0), 0u);
  }
}

TEST(LatticeStart, LeftHandedLattice) {
  GridSpec s;
  s.rows_down = true;
  EXPECT_GT(check_start(s, 0.5, 1.0), static_cast<std::size_t>(s.cols) * s.rows / 5);
}

TEST(LatticeStart, FlatGroundMergesIntoBlockHalves) {
  GridSpec s;
  s.flat = true;
  s.cols = 130;
  s.rows = 130;
  const std::size_t removed = check_start(s, 0.1, 0.2);
  // Everything but the outline, the block corners and what lies next to the outline.
  EXPECT_GT(removed, static_cast<std::size_t>(s.cols) * s.rows * 9 / 10);
}

TEST(LatticeStart, KeepsLockedPostsAndTheirCells) {
  GridSpec s;
  Grid g = make_grid(s);
  const VertexId kept = static_cast<VertexId>(40 * s.cols + 50);
  g.locked[kept] = 1;
  const std::set<std::pair<VertexId, VertexId>> before = undirected_edges(g.mesh);
  const LatticeStart start = lattice_start(g.mesh, g.points.points(), g.lattice, g.locked, 0.5, 1.0);
  EXPECT_GT(start.removed, 0u);
  // Its own star is untouched: the cells around a locked post keep their triangles.
  const Mesh& m = start.mesh;
  const std::set<std::pair<VertexId, VertexId>> after = undirected_edges(m);
  for (const auto& e : before)
    if (e.first == kept || e.second == kept) {
      EXPECT_TRUE(after.count(e)) << e.first << "-" << e.second;
    }
}

TEST(LatticeStart, PostsMissingFromTheLatticeAndTheirCellsStay) {
  // Nodata or dropped posts: the lattice has no vertex there, so the cells around them
  // are no plain cells; the vertex the mesh has there (here: still the post) stays.
  GridSpec s;
  s.seed = 9;
  s.relief = 10;
  Grid g = make_grid(s);
  std::vector<VertexId> holes;
  for (const int p : {20 * s.cols + 30, 21 * s.cols + 30, 50 * s.cols + 70}) {
    holes.push_back(g.lattice.vertex[p]);
    g.lattice.vertex[p] = kNone;
  }
  const std::vector<Vec3> samples(g.points.points().begin(), g.points.points().end());
  const LatticeStart start = lattice_start(g.mesh, g.points.points(), g.lattice, g.locked, 0.5, 1.0);
  ASSERT_GT(start.removed, 0u);
  EXPECT_EQ(check_mesh(start.mesh, g.points), std::vector<std::string>{});
  const std::set<VertexId> used(start.mesh.origins().begin(), start.mesh.origins().end());
  for (const VertexId v : holes) EXPECT_TRUE(used.count(v)) << v;
  const VerticalError err = measure_vertical_error(start.mesh, g.points, samples);
  EXPECT_EQ(err.outside, 0u);
  EXPECT_LE(err.max, 1.0);
}

TEST(LatticeStart, DoesNothingForALatticeThatIsNotTheMesh) {
  GridSpec s;
  Grid g = make_grid(s);
  auto unchanged = [&](LatticeVertices lattice) {
    const LatticeStart start = lattice_start(g.mesh, g.points.points(), lattice, g.locked, 0.5, 1.0);
    EXPECT_EQ(start.removed, 0u);
    EXPECT_EQ(start.mesh.num_triangles(), 0u);
    EXPECT_TRUE(start.samples.empty());
  };
  LatticeVertices twice = g.lattice;
  twice.vertex[5] = twice.vertex[6];  // one vertex at two posts
  unchanged(twice);
  LatticeVertices shuffled = g.lattice;  // no cell is plain
  test::Rng rng(3);
  for (std::size_t i = shuffled.vertex.size(); i > 1; --i) std::swap(shuffled.vertex[i - 1], shuffled.vertex[rng.next() % i]);
  unchanged(shuffled);
  LatticeVertices small = g.lattice;
  small.rows = 2;
  unchanged(small);
  unchanged(LatticeVertices{});
}

TEST(LatticeStart, BuildLevelsStaysCloseToTheGreedyCollapses) {
  // The bulk start only restricts the first level to the bintree's vertices; the
  // greedy collapses after it choose from those. Both hierarchies are certified, and
  // neither needs many more triangles than the other.
  for (const std::uint32_t seed : {21u, 22u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::GridModelSpec spec;
    spec.cols = 200;
    spec.rows = 170;
    spec.seed = seed;
    spec.networks = seed % 2 == 0;
    LevelsSection levels;
    levels.tolerances = {0.5, 2, 8};
    std::vector<std::size_t> tri[2];
    for (const bool lattice : {false, true}) {
      spec.lattice = lattice;
      test::GridModel gm = test::make_grid_model(spec);
      const std::vector<Vec3> samples(gm.model.points.points().begin(), gm.model.points.points().end());
      build_levels(gm.model, levels);
      for (std::size_t k = 0; k < 3; ++k) {
        const Level& lv = gm.model.levels[k];
        tri[lattice].push_back(lv.mesh.num_triangles());
        EXPECT_EQ(check_mesh(lv.mesh, gm.model.points), std::vector<std::string>{});
        const VerticalError err = measure_vertical_error(lv.mesh, gm.model.points, samples);
        EXPECT_EQ(err.outside, 0u);
        EXPECT_LE(err.max, lv.tolerance);
      }
    }
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_LE(tri[1][k], tri[0][k] * 1.05) << "level " << k;
      EXPECT_LE(tri[0][k], tri[1][k] * 1.05) << "level " << k;
    }
  }
}

}  // namespace
}  // namespace tnm
