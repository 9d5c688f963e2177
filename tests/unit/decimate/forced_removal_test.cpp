// Scheduled removals of outline vertices (build_levels' remove_at): what a tile does
// with the border vertices its borders' keep-sets drop. Properties on seeded fractal
// grids: a scheduled vertex is gone from its level on (or vetoed and kept everywhere),
// locked ones stay, the certificate, the mesh and the outline hold at every level.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include "decimate/build_levels.hpp"
#include "model/checks.hpp"
#include "partition/border_profile.hpp"
#include "unit/decimate/test_models.hpp"

namespace tnm {
namespace {

class ForcedRemoval : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(ForcedRemoval, ScheduledOutlineVerticesLeaveAtTheirStep) {
  test::GridModelSpec spec;
  spec.seed = GetParam();
  spec.cols = 48;
  spec.rows = 40;
  spec.networks = GetParam() % 2 == 0;
  test::GridModel gm = test::make_grid_model(spec);
  TNModel& m = gm.model;
  const std::vector<Vec3> samples(m.points.points().begin(), m.points.points().end());
  // The south and west edges are "borders", scheduled as a tile's are: the 1D keep-sets
  // of their height profiles (partition/border_profile.hpp), ends and nodes locked.
  LevelsSection levels;
  levels.tolerances = {0.5, 2, 8};
  const std::uint32_t count = static_cast<std::uint32_t>(levels.tolerances.size());
  std::set<VertexId> nodes;
  for (const auto& net : m.networks)
    for (const auto& node : net.nodes) nodes.insert(node.vertex);
  std::vector<std::uint32_t> remove_at(m.points.size(), kNone);
  std::map<std::pair<double, double>, std::uint32_t> step_of;  // by position
  auto border = [&](const std::vector<VertexId>& edge) {
    std::vector<double> s, z;
    std::vector<std::uint8_t> locked;
    for (std::size_t i = 0; i < edge.size(); ++i) {
      const Vec3& p = m.points[edge[i]];
      s.push_back(p.x + p.y);
      z.push_back(p.z);
      locked.push_back(i == 0 || i + 1 == edge.size() || nodes.count(edge[i]) ? 1 : 0);
    }
    const auto min_level = decimate_profile(s, z, locked, levels.tolerances);
    for (std::size_t i = 1; i + 1 < edge.size(); ++i) {
      const VertexId v = edge[i];
      m.points.add_flags(v, kPointBorder | kPointLocked);
      const std::uint32_t st = min_level[i] == 0 ? kNone : count - min_level[i];
      remove_at[v] = st;
      if (!nodes.count(v)) step_of[{m.points[v].x, m.points[v].y}] = st;
    }
  };
  std::vector<VertexId> south, west;
  for (int c = 0; c < spec.cols; ++c) south.push_back(test::grid_vertex(spec, c, 0));
  for (int r = 0; r < spec.rows; ++r) west.push_back(test::grid_vertex(spec, 0, r));
  border(south);
  border(west);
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

INSTANTIATE_TEST_SUITE_P(Seeds, ForcedRemoval, ::testing::Values(1u, 2u, 3u, 4u));

}  // namespace
}  // namespace tnm
