// Scheduled removals of outline vertices (build_levels' remove_at): what a tile does
// with the border vertices its borders' keep-sets drop, and the first level's
// checkpoint a tile's later round resumes from. Properties on seeded fractal
// grids: a scheduled vertex is gone from its level on (or vetoed and kept everywhere),
// locked ones stay, the certificate, the mesh and the outline hold at every level.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <vector>

#include "construct/build_finest_level.hpp"
#include "core/error.hpp"
#include "decimate/build_levels.hpp"
#include "model/checks.hpp"
#include "partition/border_profile.hpp"
#include "store/checkpoint_file.hpp"
#include "store/tile_file.hpp"
#include "support/synthetic.hpp"
#include "unit/decimate/test_models.hpp"

namespace tnm {
namespace {

std::uint32_t test_find(const TNModel& m, Vec2 p) {
  for (std::uint32_t v = 0; v < m.points.size(); ++v)
    if (m.points[v].x == p.x && m.points[v].y == p.y) return v;
  return kNone;
}

// The south and west edges of a grid model are "borders", scheduled as a tile's are:
// the 1D keep-sets of their height profiles (partition/border_profile.hpp), ends and
// nodes locked. step_of: each scheduled non-node vertex's step, by position.
struct Schedule {
  std::vector<std::uint32_t> remove_at;
  std::map<std::pair<double, double>, std::uint32_t> step_of;
};

Schedule schedule_borders(test::GridModel& gm, const LevelsSection& levels, double max_first_chord) {
  TNModel& m = gm.model;
  const test::GridModelSpec& spec = gm.spec;
  const std::uint32_t count = static_cast<std::uint32_t>(levels.tolerances.size());
  std::set<VertexId> nodes;
  for (const auto& net : m.networks)
    for (const auto& node : net.nodes) nodes.insert(node.vertex);
  Schedule out;
  out.remove_at.assign(m.points.size(), kNone);
  auto border = [&](const std::vector<VertexId>& edge) {
    std::vector<double> s, z;
    std::vector<std::uint8_t> locked;
    for (std::size_t i = 0; i < edge.size(); ++i) {
      const Vec3& p = m.points[edge[i]];
      s.push_back(p.x + p.y);
      z.push_back(p.z);
      locked.push_back(i == 0 || i + 1 == edge.size() || nodes.count(edge[i]) ? 1 : 0);
    }
    const auto min_level = decimate_profile(s, z, locked, levels.tolerances, max_first_chord);
    for (std::size_t i = 1; i + 1 < edge.size(); ++i) {
      const VertexId v = edge[i];
      m.points.add_flags(v, kPointBorder | kPointLocked);
      const std::uint32_t st = min_level[i] == 0 ? kNone : count - min_level[i];
      out.remove_at[v] = st;
      if (!nodes.count(v)) out.step_of[{m.points[v].x, m.points[v].y}] = st;
    }
  };
  std::vector<VertexId> south, west;
  for (int c = 0; c < spec.cols; ++c) south.push_back(test::grid_vertex(spec, c, 0));
  for (int r = 0; r < spec.rows; ++r) west.push_back(test::grid_vertex(spec, 0, r));
  border(south);
  border(west);
  return out;
}

test::GridModelSpec border_spec(std::uint32_t seed) {
  test::GridModelSpec spec;
  spec.seed = seed;
  spec.cols = 48;
  spec.rows = 40;
  spec.networks = seed % 2 == 0;
  return spec;
}

class ForcedRemoval : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(ForcedRemoval, ScheduledOutlineVerticesLeaveAtTheirStep) {
  test::GridModel gm = test::make_grid_model(border_spec(GetParam()));
  TNModel& m = gm.model;
  const std::vector<Vec3> samples(m.points.points().begin(), m.points.points().end());
  LevelsSection levels;
  levels.tolerances = {0.5, 2, 8};
  const Schedule sched = schedule_borders(gm, levels, 30 * gm.spec.spacing);
  const auto& remove_at = sched.remove_at;
  const auto& step_of = sched.step_of;
  std::vector<Vec3> vetoed;
  build_levels(m, levels, remove_at, &vetoed);
  ASSERT_EQ(m.levels.size(), 4u);
  std::set<std::pair<double, double>> veto_set;
  for (const Vec3& p : vetoed) veto_set.insert({p.x, p.y});

  std::size_t scheduled = 0;
  for (const auto& [pos, s] : step_of) scheduled += s != kNone;
  EXPECT_GT(scheduled, 20u);
  EXPECT_LT(vetoed.size(), scheduled / 2) << "most scheduled removals should succeed";
  std::printf("scheduled %zu, vetoed %zu\n", scheduled, vetoed.size());
  for (std::size_t k = 0; k < m.levels.size(); ++k) {
    const Level& lv = m.levels[k];
    EXPECT_TRUE(check_mesh(lv.mesh, m.points).empty()) << "level " << k;
    EXPECT_TRUE(check_links(m, k).empty()) << "level " << k;
    const VerticalError err = measure_vertical_error(lv.mesh, m.points, samples);
    EXPECT_LE(err.max, lv.tolerance + 1e-9) << "level " << k;
    std::set<std::pair<double, double>> present;
    for (const VertexId v : lv.mesh.origins()) present.insert({m.points[v].x, m.points[v].y});
    // Built step s makes level (levels - 1 - s); a vertex scheduled at s is absent
    // from that level and every coarser one.
    const std::size_t finest = m.levels.size() - 1;
    for (const auto& [pos, s] : step_of) {
      const bool gone = s != kNone && !veto_set.count(pos) && k + 1 + s <= finest;
      EXPECT_EQ(present.count(pos) == 0, gone)
          << "level " << k << " vertex (" << pos.first << ", " << pos.second << ") step " << s;
    }
  }
}

// Where clipping the best ear first leaves no ear within eps, another triangulation of
// the star may fit (the least worst error over all of them): on rough seeded grids it
// makes removals that were vetoed, and the levels keep their certificate and mesh.
TEST(ForcedRemoval, AStarTheEarsCannotCloseIsTriangulatedAnotherWay) {
  std::size_t vetoes_ears = 0, vetoes_all = 0;
  for (std::uint32_t seed = 1; seed <= 16; ++seed)
    for (const bool ears_only : {true, false}) {
      test::GridModelSpec spec = border_spec(seed);
      spec.relief = 300;
      test::GridModel gm = test::make_grid_model(spec);
      TNModel& m = gm.model;
      const std::vector<Vec3> samples(m.points.points().begin(), m.points.points().end());
      LevelsSection levels;
      levels.tolerances = {0.5, 2, 8};
      const Schedule sched = schedule_borders(gm, levels, 30 * gm.spec.spacing);
      std::vector<Vec3> vetoed;
      if (ears_only) setenv("TNM_TEST_EARS_ONLY", "1", 1);
      build_levels(m, levels, sched.remove_at, &vetoed);
      unsetenv("TNM_TEST_EARS_ONLY");
      (ears_only ? vetoes_ears : vetoes_all) += vetoed.size();
      for (std::size_t k = 0; k < m.levels.size(); ++k) {
        const Level& lv = m.levels[k];
        EXPECT_TRUE(check_mesh(lv.mesh, m.points).empty()) << "seed " << seed << " level " << k;
        EXPECT_TRUE(check_links(m, k).empty()) << "seed " << seed << " level " << k;
        EXPECT_LE(measure_vertical_error(lv.mesh, m.points, samples).max, lv.tolerance + 1e-9)
            << "seed " << seed << " level " << k;
      }
    }
  std::printf("vetoes: ear clipping only %zu, with the other triangulations %zu\n", vetoes_ears, vetoes_all);
  EXPECT_LT(vetoes_all, vetoes_ears);
}

// Scattered samples: some lie a few millimetres beside the border, and a triangle on a
// border chord has no apex but them while the finer mesh is there (the shape bound
// refuses it). Those removals are made on the level's own mesh instead: most vetoes
// go, and the levels keep their certificate and mesh. A profile told of the samples
// beside the line (decimate_profile's near, as build_border gives it) makes no first-level
// chord over them, and most of the vetoes left go too.
TEST(ForcedRemoval, RemovalsBlockedBySamplesBesideTheBorderAreMadeOnTheLevelsMesh) {
  enum Mode { early, late, near_known };
  std::size_t vetoes[3] = {0, 0, 0}, first_level[3] = {0, 0, 0}, scheduled = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed)
    for (const Mode mode : {early, late, near_known}) {
      test::Rng rng(seed);
      TerrainSamples t;
      const double side = 300;
      const auto height = [](double x, double y) {
        return 20 * std::sin(x / 37.0) * std::cos(y / 23.0) + 0.05 * x;
      };
      std::vector<NearSample> near;
      for (int i = 0; i < 2500; ++i) {
        const double x = rng.uniform(0.5, side - 0.5);
        const double y = i % 10 == 0 ? rng.uniform(0.001, 0.05) : rng.uniform(0.5, side - 0.5);
        t.points.push_back({x, y, height(x, y) + rng.uniform(-0.2, 0.2)});
        t.point_flags.push_back(kPointTerrain);
        if (y < 2e-3 * 60) near.push_back({x, y});
      }
      std::sort(near.begin(), near.end(), [](const NearSample& a, const NearSample& b) { return a.s < b.s; });
      // The south border: points every 2 m on y = 0 (a border's crossings), the rest of
      // the outline through the four corners.
      const std::size_t first = t.points.size();
      for (int i = 0; i <= 150; ++i) {
        const double x = i * 2.0;
        t.points.push_back({x, 0, height(x, 0)});
        t.point_flags.push_back(kPointBorder | (i == 0 || i == 150 ? kPointCorner : 0));
      }
      for (const Vec2 c : {Vec2{side, side}, Vec2{0, side}}) {
        t.points.push_back({c.x, c.y, height(c.x, c.y)});
        t.point_flags.push_back(kPointBorder | kPointCorner);
      }
      t.domain = {{0, 0}, {side, 0}, {side, side}, {0, side}};
      RulesSection rules;
      rules.snap = 0;
      rules.bridges.clear();
      TNModel m = build_finest_level(t, {}, rules, "");
      const std::vector<Vec3> samples(m.points.points().begin(), m.points.points().end());
      LevelsSection levels;
      levels.tolerances = {0.5, 2, 8};
      std::vector<double> s, z;
      std::vector<std::uint8_t> locked;
      for (std::size_t i = first; i <= first + 150; ++i) {
        s.push_back(t.points[i].x);
        z.push_back(t.points[i].z);
        locked.push_back(i == first || i == first + 150);
      }
      const auto min_level = mode == near_known
                                 ? decimate_profile(s, z, locked, levels.tolerances, 60, near, 2e-3)
                                 : decimate_profile(s, z, locked, levels.tolerances, 60);
      std::vector<std::uint32_t> remove_at(m.points.size(), kNone);
      for (std::size_t i = 0; i < s.size(); ++i) {
        const std::uint32_t v = test_find(m, {s[i], 0});
        ASSERT_NE(v, kNone);
        m.points.add_flags(v, kPointLocked);
        if (min_level[i] > 0)
          remove_at[v] = static_cast<std::uint32_t>(levels.tolerances.size() - min_level[i]);
        if (mode == late && min_level[i] > 0) ++scheduled;
      }
      if (mode == early) setenv("TNM_TEST_NO_LATE_REMOVALS", "1", 1);
      std::vector<Vec3> vetoed;
      TNModel again = m;
      build_levels(m, levels, remove_at, &vetoed);
      vetoes[mode] += vetoed.size();
      for (const Vec3& p : vetoed) first_level[mode] += remove_at[test_find(again, p.xy())] == 0;
      // A failed removal changed nothing: built with the vetoed points kept from the
      // start (what a tile keeping its build stands for), the tile is the same.
      for (const Vec3& p : vetoed) remove_at[test_find(again, p.xy())] = kNone;
      std::vector<Vec3> none;
      build_levels(again, levels, remove_at, &none);
      unsetenv("TNM_TEST_NO_LATE_REMOVALS");
      EXPECT_TRUE(none.empty()) << "seed " << seed;
      EXPECT_EQ(encode_tile(again), encode_tile(m)) << "seed " << seed;
      for (std::size_t k = 0; k < m.levels.size(); ++k) {
        const Level& lv = m.levels[k];
        EXPECT_TRUE(check_mesh(lv.mesh, m.points).empty()) << "seed " << seed << " level " << k;
        EXPECT_LE(measure_vertical_error(lv.mesh, m.points, samples).max, lv.tolerance + 1e-9)
            << "seed " << seed << " level " << k;
      }
    }
  std::printf(
      "scheduled %zu; vetoes (first level) on the finer mesh only %zu (%zu), also on the level's %zu (%zu), "
      "with the samples beside the line known %zu (%zu)\n",
      scheduled, vetoes[early], first_level[early], vetoes[late], first_level[late], vetoes[near_known],
      first_level[near_known]);
  EXPECT_GT(vetoes[early], scheduled / 20);
  EXPECT_LT(vetoes[late] * 3, vetoes[early]);
  EXPECT_LT(first_level[near_known] * 2, first_level[late]);
}

// The first level's checkpoint (LevelCheckpoint): building again from it gives the
// same tile, byte for byte, also when a removal scheduled at a coarser step was vetoed
// in between (what a tile's next round sees); a change the first level sees is not
// resumed from it.
TEST_P(ForcedRemoval, FirstLevelCheckpointResumesIdentically) {
  LevelsSection levels;
  levels.tolerances = {0.5, 2, 8};
  // Builds the seed's model with remove_at edited by `edit`, from checkpoint ck if given.
  auto build = [&](auto edit, LevelCheckpoint* ck) {
    test::GridModel gm = test::make_grid_model(border_spec(GetParam()));
    Schedule sched = schedule_borders(gm, levels, 30 * gm.spec.spacing);
    edit(sched.remove_at);
    build_levels(gm.model, levels, sched.remove_at, nullptr, ck);
    return encode_tile(gm.model);
  };
  auto same = [](std::vector<std::uint32_t>&) {};
  LevelCheckpoint first;
  const std::string round1 = build(same, &first);
  EXPECT_FALSE(first.resumed);
  ASSERT_NE(first.key, 0u);
  const LevelCheckpoint stored = decode_checkpoint(encode_checkpoint(first), "checkpoint");
  EXPECT_EQ(stored, first);

  LevelCheckpoint ck = stored;
  EXPECT_EQ(build(same, &ck), round1);
  EXPECT_TRUE(ck.resumed);

  // The first removal scheduled at step `step` is kept instead (a veto: still locked).
  auto keep_first_at = [](std::uint32_t step) {
    return [step](std::vector<std::uint32_t>& remove_at) {
      const auto it = std::find(remove_at.begin(), remove_at.end(), step);
      ASSERT_NE(it, remove_at.end()) << "no removal scheduled at step " << step;
      *it = kNone;
    };
  };
  for (const std::uint32_t step : {1u, 2u, 0u}) {
    const std::string fresh = build(keep_first_at(step), nullptr);
    ck = stored;
    EXPECT_EQ(build(keep_first_at(step), &ck), fresh) << "step " << step;
    EXPECT_EQ(ck.resumed, step != 0) << "step " << step;
    if (step == 0) {
      EXPECT_NE(ck.key, stored.key);  // replaced by this build's
    }
  }
}

TEST(LevelCheckpoint, TornOrForeignFileIsRefused) {
  LevelCheckpoint ck;
  ck.key = 42;
  ck.state.samples = {1, 2, 3};
  ck.state.sample_counts = {3};
  std::string bytes = encode_checkpoint(ck);
  EXPECT_EQ(decode_checkpoint(bytes, "c").key, 42u);
  bytes[bytes.size() / 2] ^= 1;
  EXPECT_THROW(decode_checkpoint(bytes, "c"), RuntimeError);
  EXPECT_THROW(decode_checkpoint(bytes.substr(0, bytes.size() - 3), "c"), RuntimeError);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ForcedRemoval, ::testing::Values(1u, 2u, 3u, 4u));

}  // namespace
}  // namespace tnm
