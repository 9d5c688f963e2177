#include "export/level_surface.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "export_test_util.hpp"
#include "support/synthetic.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

TEST(LevelSurface, TinyModelLevelsArePrefixesOfThePoints) {
  const TNModel m = test::tiny_model();
  for (std::size_t k = 0; k < 2; ++k) {
    const LevelSurface s = level_surface(m, k);
    EXPECT_EQ(s.level, static_cast<int>(k));
    ASSERT_EQ(s.vertices.size(), m.points.level_sizes()[k]);
    ASSERT_EQ(s.triangles.size(), m.levels[k].mesh.num_triangles());
    for (std::size_t i = 0; i < s.vertices.size(); ++i) EXPECT_EQ(s.vertices[i], m.points[i]);
    for (TriangleId t = 0; t < s.triangles.size(); ++t)
      for (int i = 0; i < 3; ++i) EXPECT_EQ(s.triangles[t][i], m.levels[k].mesh.vertex(t, i));
  }
  EXPECT_EQ(level_surface(m, 0).vertices.size(), 16u);
  EXPECT_EQ(level_surface(m, 1).vertices.size(), 20u);
}

TEST(LevelSurface, UnusedVerticesAreDroppedAndTheRestRenumberedInPointOrder) {
  // Points 0..9; one triangle on 7, 2, 5 (CCW) and one on 2, 9, 5: the surface keeps
  // 2, 5, 7, 9 as 0, 1, 2, 3.
  TNModel m;
  for (int i = 0; i < 10; ++i) m.points.add({double(i), double(i * i), double(-i)}, kPointTerrain);
  Level lv;
  lv.mesh.add_triangle(7, 2, 5);
  lv.mesh.add_triangle(2, 9, 5);
  m.levels.push_back(lv);
  const LevelSurface s = level_surface(m, 0);
  ASSERT_EQ(s.vertices.size(), 4u);
  EXPECT_EQ(s.vertices[0], m.points[2]);
  EXPECT_EQ(s.vertices[1], m.points[5]);
  EXPECT_EQ(s.vertices[2], m.points[7]);
  EXPECT_EQ(s.vertices[3], m.points[9]);
  using T = std::array<std::uint32_t, 3>;
  EXPECT_THAT(s.triangles, ::testing::ElementsAre(T{2, 0, 1}, T{0, 3, 1}));
}

TEST(LevelSurface, RandomSubsetsKeepEveryTriangleCorner) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    test::Rng rng(seed);
    TNModel m;
    const int n = 50 + static_cast<int>(rng.next() % 200);
    for (int i = 0; i < n; ++i) m.points.add({rng.uniform(), rng.uniform(), rng.uniform()}, 0);
    Level lv;
    for (int t = 0, nt = static_cast<int>(rng.next() % 60); t < nt; ++t)
      lv.mesh.add_triangle(rng.next() % n, rng.next() % n, rng.next() % n);
    m.levels.push_back(lv);
    const LevelSurface s = level_surface(m, 0);
    ASSERT_EQ(s.triangles.size(), lv.mesh.num_triangles());
    std::vector<bool> used(s.vertices.size(), false);
    for (TriangleId t = 0; t < s.triangles.size(); ++t)
      for (int i = 0; i < 3; ++i) {
        ASSERT_LT(s.triangles[t][i], s.vertices.size());
        EXPECT_EQ(s.vertices[s.triangles[t][i]], m.points[lv.mesh.vertex(t, i)]);
        used[s.triangles[t][i]] = true;
      }
    EXPECT_TRUE(std::all_of(used.begin(), used.end(), [](bool u) { return u; }))
        << "a vertex no triangle uses";
  }
}

TEST(LevelSurface, MissingLevelIsAConfigError) {
  const TNModel m = test::tiny_model();
  EXPECT_EQ(test::error_of<ConfigError>([&] { level_surface(m, 2); }),
            "export: level 2 does not exist (the model has 2 levels, 0..1)");
  EXPECT_EQ(test::error_of<ConfigError>([&] { level_surface(TNModel{}, 0); }),
            "export: level 0 does not exist (the model has 0 levels)");
}

}  // namespace
}  // namespace tnm
