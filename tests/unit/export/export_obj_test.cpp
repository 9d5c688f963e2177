#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "core/error.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export/merge_level.hpp"
#include "export_test_util.hpp"
#include "two_tiles.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

class ExportObj : public test::ExportDir {};

TEST_F(ExportObj, LineCountsAndValuesRoundTrip) {
  TNModel m = test::tiny_model();
  // Awkward doubles: the shortest representation is not enough for these at %.15g.
  m.points[0].z = 0.1 + 0.2;
  m.points[1].x = test::kTinyX0 + 30 + 1e-9;
  for (std::size_t k = 0; k < 2; ++k) {
    const auto out = dir_ / "t.obj";
    export_obj(m, {k, {}}, out);
    const LevelSurface s = level_surface(m, k);
    std::ifstream in(out);
    std::string line;
    std::size_t comments = 0;
    std::vector<Vec3> v;
    std::vector<std::array<std::uint32_t, 3>> f;
    while (std::getline(in, line)) {
      if (line.rfind("# ", 0) == 0) {
        ++comments;
      } else if (line.rfind("v ", 0) == 0) {
        char* p = line.data() + 2;
        Vec3 q;
        q.x = std::strtod(p, &p);
        q.y = std::strtod(p, &p);
        q.z = std::strtod(p, &p);
        v.push_back(q);
      } else if (line.rfind("f ", 0) == 0) {
        char* p = line.data() + 2;
        std::array<std::uint32_t, 3> t;
        for (auto& x : t) x = static_cast<std::uint32_t>(std::strtoul(p, &p, 10)) - 1;  // 1-based
        f.push_back(t);
      } else {
        ADD_FAILURE() << "unexpected line: " << line;
      }
    }
    EXPECT_EQ(comments, 1u);
    EXPECT_EQ(v.size(), k ? 20u : 16u);
    EXPECT_EQ(f.size(), k ? 24u : 18u);
    EXPECT_EQ(v, s.vertices);  // exact: %.17g round-trips
    EXPECT_EQ(f, s.triangles);
  }
  EXPECT_THAT(files(), ::testing::ElementsAre("t.obj"));
}

TEST_F(ExportObj, MergedTilesHaveTheWeldedVerticesExactly) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  const auto out = dir_ / "merged.obj";
  export_obj(std::vector<const TNModel*>{&a, &b}, {1, {}}, out);
  const LevelSurface s = merge_level({&a, &b}, 1);
  std::ifstream in(out);
  std::string line;
  std::vector<Vec3> v;
  std::size_t faces = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      char* p = line.data() + 2;
      Vec3 q;
      q.x = std::strtod(p, &p);
      q.y = std::strtod(p, &p);
      q.z = std::strtod(p, &p);
      v.push_back(q);
    } else if (line.rfind("f ", 0) == 0) {
      ++faces;
    }
  }
  EXPECT_EQ(v.size(), 15u);
  EXPECT_EQ(v, s.vertices);
  EXPECT_EQ(faces, 16u);
}

}  // namespace
}  // namespace tnm
