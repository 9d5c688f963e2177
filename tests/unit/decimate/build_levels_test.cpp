#include "decimate/build_levels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <set>
#include <vector>

#include "core/error.hpp"
#include "model/checks.hpp"
#include "model/predicates.hpp"
#include "unit/decimate/test_models.hpp"

namespace tnm {
namespace {

using test::GridModelSpec;

struct Built {
  test::GridModel gm;
  std::vector<Vec3> samples;  // the finest points before build_levels
  Mesh finest;                // the finest mesh before build_levels
  std::vector<LevelStats> stats;
  double cpu_seconds = 0;  // process CPU time (robust to a busy machine)
};

Built build(const GridModelSpec& spec, const LevelsSection& levels) {
  Built b{test::make_grid_model(spec), {}, {}, {}, 0};
  const auto pts = b.gm.model.points.points();
  b.samples.assign(pts.begin(), pts.end());
  b.finest = b.gm.model.levels[0].mesh;
  const std::clock_t start = std::clock();
  b.stats = build_levels(b.gm.model, levels);
  b.cpu_seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  return b;
}

LevelsSection tolerances(std::vector<double> t) {
  LevelsSection l;
  l.tolerances = std::move(t);
  return l;
}

std::set<VertexId> used_vertices(const Mesh& m) { return {m.origins().begin(), m.origins().end()}; }

double polyline_distance(Vec2 p, const TNModel& m, std::span<const VertexId> chain) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < chain.size(); ++i)
    best = std::min(best, distance2_point_segment(p, m.points[chain[i]].xy(), m.points[chain[i + 1]].xy()));
  return std::sqrt(best);
}

bool is_subsequence(std::span<const VertexId> a, std::span<const VertexId> b) {
  std::size_t j = 0;
  for (VertexId v : b)
    if (j < a.size() && a[j] == v) ++j;
  return j == a.size();
}

double mesh_area(const Mesh& mesh, const PointStore& P) {
  double area = 0;
  for (TriangleId t = 0; t < mesh.num_triangles(); ++t) {
    const Vec3 &a = P[mesh.vertex(t, 0)], &b = P[mesh.vertex(t, 1)], &c = P[mesh.vertex(t, 2)];
    area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
  }
  return area;
}

// Every property of DESIGN.md section 4 that can be checked from outside, by brute force.
void check_hierarchy(const Built& b, bool crossings) {
  const TNModel& m = b.gm.model;
  const std::size_t N = m.levels.size() - 1;
  ASSERT_EQ(b.stats.size(), N);
  const auto& sizes = m.points.level_sizes();
  ASSERT_EQ(sizes.size(), N + 1);
  EXPECT_EQ(sizes.back(), m.points.size());
  const Level& finest = m.levels.back();
  const Box2 box = [&] {
    Box2 bb;
    for (const Vec3& p : b.samples) bb.expand(p.x, p.y);
    return bb;
  }();
  const double full_area = box.width() * box.height();
  std::vector<Vec3> lake_samples;
  for (VertexId v : b.gm.lake_vertices) lake_samples.push_back(b.samples[v]);

  std::set<VertexId> finer;
  for (std::size_t k = N + 1; k-- > 0;) {
    SCOPED_TRACE("level " + std::to_string(k));
    const Level& lv = m.levels[k];
    EXPECT_EQ(check_mesh(lv.mesh, m.points), std::vector<std::string>{});
    EXPECT_EQ(check_links(m, k), std::vector<std::string>{});
    if (crossings) {
      EXPECT_EQ(check_link_crossings(m, k), std::vector<std::string>{});
    }

    // The certificate, measured independently of the decimator's bookkeeping.
    const VerticalError err = measure_vertical_error(lv.mesh, m.points, b.samples);
    EXPECT_EQ(err.outside, 0u);
    EXPECT_EQ(err.count, b.samples.size());
    EXPECT_LE(err.max, lv.tolerance + 1e-9);
    EXPECT_GE(lv.max_error, err.max - 1e-9);
    // The figures the tile and the manifest keep are the bookkeeping's: the same as a
    // measurement against the model's own points.
    const VerticalError own = measure_vertical_error(lv.mesh, m.points, m.points.points());
    EXPECT_NEAR(lv.max_error, own.max, 1e-9);
    EXPECT_NEAR(lv.rmse, own.rmse, 1e-9);
    if (k < N) {
      EXPECT_EQ(b.stats[k].vertices, sizes[k]);
      EXPECT_EQ(b.stats[k].triangles, lv.mesh.num_triangles());
      EXPECT_GE(lv.tolerance, m.levels[k + 1].tolerance);
    }

    // Nesting and the progressive prefix.
    const std::set<VertexId> used = used_vertices(lv.mesh);
    EXPECT_EQ(used.size(), sizes[k]);
    if (!used.empty()) {
      EXPECT_EQ(*used.begin(), 0u);
      EXPECT_EQ(*used.rbegin(), sizes[k] - 1);
    }
    if (k < N) {
      EXPECT_TRUE(std::includes(finer.begin(), finer.end(), used.begin(), used.end()));
    }
    finer = used;

    // The outline never changes: same area, every boundary edge on one side of the box.
    EXPECT_NEAR(mesh_area(lv.mesh, m.points), full_area, 1e-9 * full_area);
    for (HalfEdgeId h = 0; h < lv.mesh.num_half_edges(); ++h) {
      if (!lv.mesh.is_boundary(h)) continue;
      const Vec3 &p = m.points[lv.mesh.origin(h)], &q = m.points[lv.mesh.dest(h)];
      const bool same_side = (p.x == box.min_x && q.x == box.min_x) ||
                             (p.x == box.max_x && q.x == box.max_x) ||
                             (p.y == box.min_y && q.y == box.min_y) || (p.y == box.max_y && q.y == box.max_y);
      EXPECT_TRUE(same_side) << "boundary edge " << lv.mesh.origin(h) << "-" << lv.mesh.dest(h);
    }

    // Networks: same links at every level, chains nested, within delta of the original.
    ASSERT_EQ(lv.chains.size(), m.networks.size());
    for (std::size_t n = 0; n < m.networks.size(); ++n) {
      ASSERT_EQ(lv.chains[n].num_links(), m.networks[n].links.size());
      for (LinkId l = 0; l < m.networks[n].links.size(); ++l) {
        const auto chain = lv.chains[n].chain(l);
        const auto original = finest.chains[n].chain(l);
        EXPECT_TRUE(is_subsequence(chain, original));
        if (k + 1 <= N) {
          EXPECT_TRUE(is_subsequence(chain, m.levels[k + 1].chains[n].chain(l)));
        }
        for (VertexId v : original)
          EXPECT_LE(polyline_distance(m.points[v].xy(), m, chain), lv.horizontal + 1e-9)
              << m.networks[n].name << " link " << l;
        if (m.networks[n].cls == NetworkClass::river) {
          for (std::size_t i = 0; i + 1 < chain.size(); ++i)
            EXPECT_GE(m.points[chain[i]].z, m.points[chain[i + 1]].z);
        }
        if (m.networks[n].cls == NetworkClass::lake) {
          EXPECT_GE(chain.size(), 4u);  // a closed ring keeps at least a triangle
          for (VertexId v : chain) EXPECT_EQ(m.points[v].z, b.gm.lake_z);
        }
      }
      for (const Node& node : m.networks[n].nodes) EXPECT_TRUE(used.count(node.vertex)) << "node " << node.id;
    }
    for (const Bridge& br : m.bridges) EXPECT_TRUE(used.count(br.vertex));
    // The lake ring is constrained, so the surface inside this level's ring stays
    // exactly flat (posts the simplified ring leaves outside are within eps anyway).
    if (!lake_samples.empty()) {
      const auto ring = lv.chains[b.gm.lake].chain(0);
      std::vector<Vec3> inside;
      for (const Vec3& p : lake_samples) {
        bool in = false;  // crossing number; points on the ring count as inside
        bool on = false;
        for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
          const Vec3 &a = m.points[ring[i]], &c = m.points[ring[i + 1]];
          if (distance2_point_segment(p.xy(), a.xy(), c.xy()) < 1e-12) on = true;
          if ((a.y > p.y) != (c.y > p.y) && p.x < a.x + (p.y - a.y) * (c.x - a.x) / (c.y - a.y)) in = !in;
        }
        if (in || on) inside.push_back(p);
      }
      EXPECT_GT(inside.size(), lake_samples.size() / 2);
      const VerticalError lake = measure_vertical_error(lv.mesh, m.points, inside);
      EXPECT_EQ(lake.outside, 0u);
      EXPECT_LE(lake.max, 1e-9);
    }
  }
  EXPECT_EQ(m.levels.back().max_error, 0);
}

struct Case {
  int cols, rows;
  std::uint32_t seed;
  double spacing = 10, stretch_y = 1;
  bool round_lake = false;
  bool lattice = true;  // the first level starts from the bulk coarsening of the grid
};

class HierarchyProperties : public ::testing::TestWithParam<Case> {};

TEST_P(HierarchyProperties, CertificateMeshLinksNestingOutline) {
  const Case c = GetParam();
  GridModelSpec spec;
  spec.cols = c.cols;
  spec.rows = c.rows;
  spec.seed = c.seed;
  spec.spacing = c.spacing;
  spec.stretch_y = c.stretch_y;
  spec.round_lake = c.round_lake;
  spec.lattice = c.lattice;
  spec.alternate_diagonals = c.seed % 2 == 1;
  const Built b = build(spec, tolerances({0.5, 2, 8}));
  check_hierarchy(b, true);
  // The finest level is the input's (only renumbered; its twins are rebuilt after the
  // levels): the same triangles in the same order, twins and flags.
  const Mesh& finest = b.gm.model.levels.back().mesh;
  ASSERT_EQ(finest.num_half_edges(), b.finest.num_half_edges());
  EXPECT_TRUE(std::equal(finest.twins().begin(), finest.twins().end(), b.finest.twins().begin()));
  EXPECT_TRUE(std::equal(finest.all_flags().begin(), finest.all_flags().end(), b.finest.all_flags().begin()));
  for (HalfEdgeId h = 0; h < finest.num_half_edges(); ++h)
    ASSERT_EQ(b.gm.model.points[finest.origin(h)], b.samples[b.finest.origin(h)]) << "half-edge " << h;
  // The hierarchy actually coarsens.
  const auto& sizes = b.gm.model.points.level_sizes();
  EXPECT_LT(sizes[0], sizes[1]);
  EXPECT_LT(sizes[1], sizes[2]);
  EXPECT_LT(sizes[2], sizes[3]);
}

INSTANTIATE_TEST_SUITE_P(Grids, HierarchyProperties,
                         ::testing::Values(Case{40, 30, 1}, Case{40, 30, 2}, Case{80, 60, 3}, Case{80, 60, 4},
                                           Case{120, 100, 5}, Case{120, 100, 6},
                                           // Inexact, anisotropic spacings (like a geographic DEM put
                                           // on metres): grid-collinear posts are only nearly collinear.
                                           Case{60, 50, 7, 7.47, 1.2410}, Case{100, 90, 8, 7.47, 1.2410},
                                           Case{120, 100, 9, 0.3, 3.1},
                                           // A closed ring with many corners (staircase circle).
                                           Case{100, 120, 10, 10, 1, true},
                                           Case{140, 120, 11, 7.47, 1.2410, true},
                                           // Greedy collapses alone (scattered points have no lattice).
                                           Case{80, 60, 12, 10, 1, false, false},
                                           Case{100, 120, 13, 7.47, 1.2410, true, false}),
                         [](const auto& info) {
                           return std::to_string(info.param.cols) + "x" + std::to_string(info.param.rows) +
                                  "_seed" + std::to_string(info.param.seed) +
                                  (info.param.lattice ? "" : "_greedy_only");
                         });

TEST(BuildLevels, ExplicitHorizontalToleranceAndNoNetworks) {
  for (std::uint32_t seed : {11u, 12u}) {
    GridModelSpec spec;
    spec.cols = 70;
    spec.rows = 50;
    spec.seed = seed;
    LevelsSection l = tolerances({1, 4});
    l.horizontal = {0.5, 3};
    check_hierarchy(build(spec, l), true);
    // delta = 0: only exactly collinear link vertices may go (the check above measures
    // every original link vertex against the simplified chain within 1e-9).
    l.horizontal = {0, 0};
    const Built straight = build(spec, l);
    check_hierarchy(straight, true);
    const TNModel& m = straight.gm.model;
    for (std::size_t n = 0; n < m.networks.size(); ++n)
      for (LinkId k = 0; k < m.networks[n].links.size(); ++k) {
        const auto fine = m.levels.back().chains[n].chain(k);
        const auto coarse = m.levels[0].chains[n].chain(k);
        const std::set<VertexId> kept(coarse.begin(), coarse.end());
        for (std::size_t i = 1; i + 1 < fine.size(); ++i) {
          if (orient2d(m.points[fine[i - 1]].xy(), m.points[fine[i]].xy(), m.points[fine[i + 1]].xy()) != 0) {
            EXPECT_TRUE(kept.count(fine[i])) << m.networks[n].name << " link " << k << " lost a corner";
          }
        }
      }
    spec.networks = false;
    check_hierarchy(build(spec, tolerances({1, 4})), false);
  }
}

// A plane is represented exactly by two triangles; a straight road across it keeps
// only its nodes. After the flips every unconstrained edge is locally Delaunay (the
// river falls with the plane, so no height changes and every flip keeps the certificate).
TEST(BuildLevels, PlaneCollapsesToItsCornersAndNodes) {
  GridModelSpec spec;
  spec.cols = 30;
  spec.rows = 20;
  spec.plane_x = -0.3;
  spec.plane_y = 0.01;
  spec.lake = false;
  spec.tributary = false;
  spec.networks = false;
  Built b = build(spec, tolerances({1e-6}));
  check_hierarchy(b, false);
  EXPECT_EQ(b.gm.model.points.level_sizes()[0], 4u);
  EXPECT_EQ(b.gm.model.levels[0].mesh.num_triangles(), 2u);

  spec.networks = true;
  b = build(spec, tolerances({1e-6}));
  check_hierarchy(b, true);
  const TNModel& m = b.gm.model;
  const auto& road = m.levels[0].chains[b.gm.road];
  for (LinkId l = 0; l < road.num_links(); ++l) EXPECT_EQ(road.chain(l).size(), 2u);  // straight: nodes only
  const Mesh& mesh = m.levels[0].mesh;
  for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h) {
    const HalfEdgeId g = mesh.twin(h);
    if (g == kNone || mesh.is_constrained(h)) continue;
    const Vec2 p = m.points[mesh.origin(h)].xy(), q = m.points[mesh.dest(h)].xy();
    const Vec2 r = m.points[mesh.origin(Mesh::prev(h))].xy(), s = m.points[mesh.origin(Mesh::prev(g))].xy();
    // incircle(p, q, r, s) <= 0 in exact-enough doubles (integer-ish coordinates here).
    const double adx = p.x - s.x, ady = p.y - s.y, bdx = q.x - s.x, bdy = q.y - s.y, cdx = r.x - s.x,
                 cdy = r.y - s.y;
    const double det = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) +
                       (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy) +
                       (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
    EXPECT_LE(det, 1e-6) << "edge " << mesh.origin(h) << "-" << mesh.dest(h) << " is not locally Delaunay";
  }
}

TEST(BuildLevels, TargetPercentReachesTheRequestedShares) {
  for (std::uint32_t seed : {21u, 22u, 23u}) {
    GridModelSpec spec;
    spec.cols = 90;
    spec.rows = 70;
    spec.seed = seed;
    LevelsSection l;
    l.target_percent = {50, 25, 10};
    const Built b = build(spec, l);
    check_hierarchy(b, true);
    const auto& sizes = b.gm.model.points.level_sizes();
    const std::size_t n = sizes.back();
    // Nodes etc. permitting, every share is met exactly (the loop stops at the target).
    EXPECT_EQ(sizes[2], static_cast<std::size_t>(std::llround(0.50 * n)));
    EXPECT_EQ(sizes[1], static_cast<std::size_t>(std::llround(0.25 * n)));
    EXPECT_EQ(sizes[0], static_cast<std::size_t>(std::llround(0.10 * n)));
    const auto& lv = b.gm.model.levels;
    EXPECT_LE(lv[2].tolerance, lv[1].tolerance);
    EXPECT_LE(lv[1].tolerance, lv[0].tolerance);
    EXPECT_GT(lv[0].tolerance, 0);
  }
}

TEST(BuildLevels, TargetPercentStopsWhereLegalityDoes) {
  GridModelSpec spec;
  spec.cols = 30;
  spec.rows = 20;
  spec.plane_x = 0.2;
  spec.networks = false;
  LevelsSection l;
  l.target_percent = {1};  // 6 of 600 vertices: only the 4 corners can stay
  const Built b = build(spec, l);
  check_hierarchy(b, false);
  EXPECT_EQ(b.gm.model.points.level_sizes()[0], 6u);
  l.target_percent = {0.1};
  const Built c = build(spec, l);
  EXPECT_EQ(c.gm.model.points.level_sizes()[0], 4u);
}

TEST(BuildLevels, Deterministic) {
  GridModelSpec spec;
  spec.cols = 80;
  spec.rows = 64;
  spec.seed = 31;
  const Built a = build(spec, tolerances({0.5, 2, 8}));
  const Built b = build(spec, tolerances({0.5, 2, 8}));
  const TNModel &x = a.gm.model, &y = b.gm.model;
  EXPECT_TRUE(std::equal(x.points.points().begin(), x.points.points().end(), y.points.points().begin(),
                         y.points.points().end()));
  EXPECT_TRUE(std::equal(x.points.all_flags().begin(), x.points.all_flags().end(),
                         y.points.all_flags().begin(), y.points.all_flags().end()));
  EXPECT_EQ(x.points.level_sizes(), y.points.level_sizes());
  EXPECT_TRUE(x.levels == y.levels);
  EXPECT_TRUE(x.networks == y.networks);
  EXPECT_TRUE(x.bridges == y.bridges);
}

// Half the grid at one height: thousands of zero-error collapses, which must neither
// stall (high-valence fans) nor leave many vertices behind.
TEST(BuildLevels, FlatHalfDecimatesToAFewVertices) {
  GridModelSpec spec;
  spec.cols = 240;
  spec.rows = 200;
  spec.seed = 41;
  spec.flat_west_half = true;
  spec.networks = false;
  const Built b = build(spec, tolerances({0.5, 2}));
  check_hierarchy(b, false);
  const TNModel& m = b.gm.model;
  const double x_flat = (spec.cols / 2 - 2) * spec.spacing;  // strictly inside the flat half
  for (std::size_t k = 0; k < 2; ++k) {
    std::size_t inside = 0;
    for (VertexId v : used_vertices(m.levels[k].mesh)) {
      const Vec3& p = m.points[v];
      if (p.x < x_flat && p.x > 0 && p.y > 0 && p.y < (spec.rows - 1) * spec.spacing) ++inside;
    }
    // Locked corners can fan the flat half, but unlocked vertices have bounded valence,
    // so a few apexes may stay for the ~200 vertices of the wall along the slope.
    EXPECT_LE(inside, 20u) << "level " << k;
  }
  // Before the valence bound this case took minutes (quadratic hubs); now well under 1 s.
  EXPECT_LT(b.cpu_seconds, 10.0);
}

TEST(BuildLevels, RejectsBadLevelsAndModels) {
  GridModelSpec spec;
  spec.cols = 10;
  spec.rows = 8;
  test::GridModel gm = test::make_grid_model(spec);
  TNModel m = gm.model;
  EXPECT_THROW(build_levels(m, tolerances({2, 1})), ConfigError);
  LevelsSection both = tolerances({1});
  both.target_percent = {50};
  EXPECT_THROW(build_levels(m, both), ConfigError);
  LevelsSection h = tolerances({1, 2});
  h.horizontal = {1};
  EXPECT_THROW(build_levels(m, h), ConfigError);
  LevelsSection p;
  p.target_percent = {10, 50};
  EXPECT_THROW(build_levels(m, p), ConfigError);
  m.levels.push_back(m.levels[0]);
  EXPECT_THROW(build_levels(m, tolerances({1})), RuntimeError);
}

// eps = 0 removes exactly the vertices that add nothing (here: a flat lake, a planar
// strip), and the certificate is exact.
TEST(BuildLevels, ZeroToleranceRemovesOnlyRedundantVertices) {
  GridModelSpec spec;
  spec.cols = 60;
  spec.rows = 40;
  spec.seed = 51;
  spec.flat_west_half = true;
  const Built b = build(spec, tolerances({0}));
  check_hierarchy(b, true);
  EXPECT_LE(b.gm.model.levels[0].max_error, 1e-9);  // rounding of the plane evaluation only
  EXPECT_LT(b.gm.model.points.level_sizes()[0], b.gm.model.points.level_sizes()[1] * 3 / 4);
}

TEST(BuildLevels, NoTolerancesKeepsTheFinestLevelAlone) {
  GridModelSpec spec;
  spec.cols = 12;
  spec.rows = 9;
  test::GridModel gm = test::make_grid_model(spec);
  const Level before = gm.model.levels[0];
  const auto stats = build_levels(gm.model, LevelsSection{});
  EXPECT_TRUE(stats.empty());
  ASSERT_EQ(gm.model.levels.size(), 1u);
  EXPECT_EQ(gm.model.points.level_sizes(), std::vector<std::uint32_t>{static_cast<std::uint32_t>(12 * 9)});
}

}  // namespace
}  // namespace tnm
