// export_tiles3d: the tileset's tree, geometric errors, content files and bounding
// boxes, on two seeded tiles of rough terrain, and how it replaces or refuses `dir`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export_test_util.hpp"
#include "glb_reader.hpp"
#include "grid_model.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ExportTiles3d = test::ExportDir;

// Two adjacent 64 km tiles of rough seeded terrain (2 km posts, 2500 m relief) in
// UTM 13N, four levels (strides 8, 4, 2, 1). Large enough for the earth's curvature
// to matter (a flat box in lon/lat/height would not hold these triangles).
std::array<TNModel, 2> rough_tiles(std::uint32_t seed) {
  std::array<TNModel, 2> t;
  for (int i = 0; i < 2; ++i) {
    test::Grid g = test::fractal_grid(33, 33, 2000.0, seed + i, 2500.0);
    g.x0 = 430000 + i * 64000.0;
    g.y0 = 4700000;
    t[i] = test::grid_model(g, {8, 4, 2, 1}, test::utm13n_wkt());
  }
  // The shared border column must be bit-identical, as in a real store.
  for (int r = 0; r < 33; ++r)
    t[1].points[static_cast<VertexId>(r * 33)] = t[0].points[static_cast<VertexId>(r * 33 + 32)];
  return t;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

struct Box {
  Vec3 c, h[3];
  explicit Box(const json& bv) {
    const auto& b = bv.at("box");
    EXPECT_EQ(b.size(), 12u);
    c = {b[0], b[1], b[2]};
    for (int i = 0; i < 3; ++i) h[i] = {b[3 + 3 * i], b[4 + 3 * i], b[5 + 3 * i]};
  }
  bool contains(const Vec3& p) const {
    const Vec3 d = {p.x - c.x, p.y - c.y, p.z - c.z};
    for (const Vec3& a : h) {
      const double aa = a.x * a.x + a.y * a.y + a.z * a.z;
      if (std::abs(d.x * a.x + d.y * a.y + d.z * a.z) > aa * (1 + 1e-12)) return false;
    }
    return true;
  }
};

// All positions of a glb (terrain and lines) in ECEF.
std::vector<Vec3> glb_points(const tinygltf::Model& m, std::size_t* terrain_vertices,
                             std::size_t* triangles) {
  std::vector<Vec3> out;
  const auto& t = test::node_named(m, "tnm")->translation;
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      const auto pos = test::read_vec3(m, p.attributes.at("POSITION"));
      if (mesh.name == "terrain") {
        *terrain_vertices = pos.size();
        *triangles = m.accessors.at(p.indices).count / 3;
      }
      for (const auto& q : pos) out.push_back(test::frame_point(t, q));
    }
  return out;
}

TEST_F(ExportTiles3d, ChainPerTileWithTheLevelErrorsAndBoxesHoldingAllContent) {
  for (std::uint32_t seed : {5u, 21u}) {
    const auto tiles = rough_tiles(seed);
    const std::vector<double> errors = {30, 20, 10, 0};
    const fs::path dir = dir_ / ("ts" + std::to_string(seed));
    const Tiles3dStats s =
        export_tiles3d(tiles_from_models({&tiles[0], &tiles[1]}, {"0_0", "1_0"}), {}, errors, dir);
    EXPECT_EQ(s.tiles, 2u);
    EXPECT_EQ(s.levels, 4u);
    EXPECT_EQ(s.contents, 8u);
    const json ts = read_json(dir / "tileset.json");
    EXPECT_EQ(ts.at("asset").at("version"), "1.1");
    const json& root = ts.at("root");
    EXPECT_FALSE(root.contains("content"));
    EXPECT_EQ(root.at("refine"), "REPLACE");
    EXPECT_GE(root.at("geometricError").get<double>(), 2 * errors[0]);
    EXPECT_EQ(ts.at("geometricError"), root.at("geometricError"));
    const Box root_box(root.at("boundingVolume"));
    ASSERT_EQ(root.at("children").size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string name = i == 0 ? "0_0" : "1_0";
      std::vector<Box> ancestors = {root_box};
      const json* node = &root.at("children")[i];
      for (std::size_t k = 0; k < errors.size(); ++k) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " tile " + name + " level " + std::to_string(k));
        EXPECT_EQ(node->at("geometricError").get<double>(), errors[k]);
        EXPECT_EQ(node->at("refine"), "REPLACE");
        const std::string uri = node->at("content").at("uri");
        EXPECT_EQ(uri, "content/L" + std::to_string(k) + "/" + name + ".glb");
        const tinygltf::Model m = test::load_glb(dir / uri);
        std::size_t nv = 0, nt = 0;
        const auto pts = glb_points(m, &nv, &nt);
        const LevelSurface surf = level_surface(tiles[i], k);
        EXPECT_EQ(nv, surf.vertices.size());
        EXPECT_EQ(nt, surf.triangles.size());
        ancestors.emplace_back(node->at("boundingVolume"));
        std::size_t outside = 0;
        for (const Vec3& p : pts)
          for (const Box& b : ancestors) outside += !b.contains(p);
        EXPECT_EQ(outside, 0u);
        if (k + 1 < errors.size()) {
          ASSERT_EQ(node->at("children").size(), 1u);
          node = &node->at("children")[0];
        } else {
          EXPECT_FALSE(node->contains("children"));
        }
      }
    }
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST_F(ExportTiles3d, LevelErrorsDefaultToTheTilesTolerances) {
  const auto tiles = rough_tiles(3);
  export_tiles3d(tiles_from_models({&tiles[0]}, {"0_0"}), {}, {}, dir_ / "ts");
  const json ts = read_json(dir_ / "ts" / "tileset.json");
  const json* node = &ts.at("root").at("children")[0];
  for (std::size_t k = 0; k < tiles[0].levels.size(); ++k) {
    EXPECT_EQ(node->at("geometricError").get<double>(), tiles[0].levels[k].tolerance);
    if (node->contains("children")) node = &node->at("children")[0];
  }
}

TEST_F(ExportTiles3d, ReplacesAPreviousTilesetAndRefusesAnythingElse) {
  const auto tiles = rough_tiles(9);
  const auto src = tiles_from_models({&tiles[0], &tiles[1]}, {"0_0", "1_0"});
  const fs::path dir = dir_ / "ts";
  export_tiles3d(src, {}, {30, 20, 10, 0}, dir);
  std::ofstream(dir / "stale.txt") << "from before";
  export_tiles3d(src, {}, {30, 20, 10, 0}, dir);  // a previous tileset: replaced whole
  EXPECT_TRUE(fs::exists(dir / "tileset.json"));
  EXPECT_FALSE(fs::exists(dir / "stale.txt"));

  fs::create_directories(dir_ / "empty");
  export_tiles3d(src, {}, {30, 20, 10, 0}, dir_ / "empty");
  EXPECT_TRUE(fs::exists(dir_ / "empty" / "tileset.json"));

  fs::create_directories(dir_ / "mine");
  std::ofstream(dir_ / "mine" / "keep.txt") << "not a tileset";
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_tiles3d(src, {}, {30, 20, 10, 0}, dir_ / "mine");
              }),
              ::testing::HasSubstr("tileset.json"));
  EXPECT_TRUE(fs::exists(dir_ / "mine" / "keep.txt"));
  EXPECT_FALSE(fs::exists(dir_ / "mine" / "tileset.json"));
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THROW(export_tiles3d(src, {}, {30, 20, 10, 0}, dir_ / "file"), ConfigError);

  // A failure after the work started (wrong level count) leaves the previous tileset.
  const auto before = fs::file_size(dir / "tileset.json");
  EXPECT_THAT(test::error_of<RuntimeError>([&] {
                export_tiles3d(src, {}, {30, 20, 0}, dir);
              }),
              ::testing::HasSubstr("4 levels, expected 3"));
  EXPECT_EQ(fs::file_size(dir / "tileset.json"), before);
  EXPECT_EQ(files(), (std::vector<std::string>{"empty", "file", "mine", "ts"}));
}

}  // namespace
}  // namespace tnm
