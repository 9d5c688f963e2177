#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "export/check_watertight.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export/merge_level.hpp"
#include "export_test_util.hpp"
#include "ply_reader.hpp"
#include "store/tile_file.hpp"
#include "two_tiles.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

using test::Ply;
using test::read_ply;
using ::testing::HasSubstr;

class ExportPly : public test::ExportDir {};

TEST_F(ExportPly, ReadsBackTheLevelsVerticesAndFaces) {
  const TNModel m = test::tiny_model();
  for (std::size_t k = 0; k < 2; ++k) {
    const auto out = dir_ / ("level" + std::to_string(k) + ".ply");
    ExportOptions opt;
    opt.level = k;
    export_ply(m, opt, out);
    const Ply ply = read_ply(out);
    EXPECT_THAT(ply.header,
                ::testing::ElementsAre(
                    "ply", "format binary_little_endian 1.0", "comment tnm level " + std::to_string(k),
                    "element vertex " + std::to_string(k ? 20 : 16), "property double x", "property double y",
                    "property double z", "element face " + std::to_string(k ? 24 : 18),
                    "property list uchar uint vertex_indices", "end_header"));
    const LevelSurface s = level_surface(m, k);
    EXPECT_EQ(ply.vertices, s.vertices);
    EXPECT_EQ(ply.faces, s.triangles);
    // The coarse level's vertices are the first 16 points, bit for bit.
    for (std::size_t i = 0; i < ply.vertices.size(); ++i) EXPECT_EQ(ply.vertices[i], m.points[i]);
  }
  EXPECT_THAT(files(), ::testing::ElementsAre("level0.ply", "level1.ply"));
}

TEST_F(ExportPly, OverwritesAndFailsCleanly) {
  const TNModel m = test::tiny_model();
  const auto out = dir_ / "t.ply";
  export_ply(m, {}, out);
  export_ply(m, {1, {}}, out);
  EXPECT_EQ(read_ply(out).faces.size(), 24u);
  // Parent is a regular file: RuntimeError naming the output, nothing left behind.
  const auto bad = out / "x.ply";
  EXPECT_THAT(test::error_of<RuntimeError>([&] { export_ply(m, {}, bad); }),
              HasSubstr(bad.string() + ": cannot write (create " + bad.string() + ".tmp."));
  EXPECT_THAT(files(), ::testing::ElementsAre("t.ply"));
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_ply(m, {0, {"canals"}}, dir_ / "c.ply");
              }),
              HasSubstr("unknown network 'canals' (available: rivers, lakes, roads)"));
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_ply(m, {5, {}}, dir_ / "c.ply");
              }),
              HasSubstr("level 5 does not exist"));
  EXPECT_THAT(files(), ::testing::ElementsAre("t.ply"));
}

TEST_F(ExportPly, MergedTilesReReadWithTheWeldedVertexCount) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  const auto out = dir_ / "merged.ply";
  export_ply(std::vector<const TNModel*>{&a, &b}, {1, {}}, out);
  const Ply ply = read_ply(out);
  EXPECT_THAT(ply.header, ::testing::Contains("element vertex 15"));
  EXPECT_THAT(ply.header, ::testing::Contains("element face 16"));
  ASSERT_EQ(ply.vertices.size(), 15u);  // 9 + 9 - 3 welded border posts
  ASSERT_EQ(ply.faces.size(), 16u);
  const LevelSurface merged = merge_level({&a, &b}, 1);
  EXPECT_EQ(ply.vertices, merged.vertices);
  EXPECT_EQ(ply.faces, merged.triangles);
  // Every border post once, bit for bit.
  for (int r = 0; r < 3; ++r)
    EXPECT_EQ(std::count(ply.vertices.begin(), ply.vertices.end(), test::two_post(2, r)), 1) << r;
  // The re-read mesh is watertight with its boundary on the outline only.
  LevelSurface back;
  back.vertices = ply.vertices;
  back.triangles = ply.faces;
  const WatertightReport rep = check_watertight(back);
  EXPECT_EQ(rep.boundary_edges, 12u);
  EXPECT_EQ(rep.non_manifold_edges, 0u);
  // Coarse level: 6 vertices.
  export_ply(std::vector<const TNModel*>{&a, &b}, {0, {}}, out);
  EXPECT_EQ(read_ply(out).vertices.size(), 6u);
}

TEST_F(ExportPly, TileFilesAndModelsGiveTheSameBytesAndOneTileIsTheSingleExport) {
  const TNModel a = test::two_tile(0), b = test::two_tile(1);
  write_tile(dir_ / "0_0.tnt", a);
  write_tile(dir_ / "1_0.tnt", b);
  export_ply(std::vector<std::filesystem::path>{dir_ / "0_0.tnt", dir_ / "1_0.tnt"}, {1, {}},
             dir_ / "files.ply");
  export_ply(std::vector<const TNModel*>{&a, &b}, {1, {}}, dir_ / "models.ply");
  EXPECT_EQ(read_file(dir_ / "files.ply"), read_file(dir_ / "models.ply"));
  const TNModel m = test::tiny_model();
  export_ply(m, {1, {}}, dir_ / "single.ply");
  export_ply(std::vector<const TNModel*>{&m}, {1, {}}, dir_ / "list.ply");
  EXPECT_EQ(read_file(dir_ / "single.ply"), read_file(dir_ / "list.ply"));
  // Errors name the tile; nothing is left behind.
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_ply(std::vector<std::filesystem::path>{dir_ / "0_0.tnt", dir_ / "1_0.tnt"}, {3, {}},
                           dir_ / "bad.ply");
              }),
              HasSubstr("export: tile 0_0: level 3 does not exist"));
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_ply(std::vector<const TNModel*>{&a}, {0, {"rivers"}}, dir_ / "bad.ply");
              }),
              HasSubstr("unknown network 'rivers' (available: none)"));
  EXPECT_THAT(test::error_of<RuntimeError>([&] {
                export_ply(std::vector<std::filesystem::path>{dir_ / "0_0.tnt", dir_ / "9_9.tnt"}, {1, {}},
                           dir_ / "bad.ply");
              }),
              HasSubstr("9_9.tnt: cannot read"));
  EXPECT_THAT(
      test::error_of<ConfigError>([&] { export_ply(std::vector<const TNModel*>{}, {}, dir_ / "bad.ply"); }),
      HasSubstr("no tiles"));
  EXPECT_THAT(files(), ::testing::ElementsAre("0_0.tnt", "1_0.tnt", "files.ply", "list.ply", "models.ply",
                                              "single.ply"));
}

}  // namespace
}  // namespace tnm
