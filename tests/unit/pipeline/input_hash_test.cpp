#include "pipeline/input_hash.hpp"

#include <gtest/gtest.h>

namespace tnm {
namespace {

JobConfig base() {
  JobConfig c;
  TerrainInput t;
  t.path = "/data/dem.tif";
  c.terrain.push_back(t);
  c.levels.tolerances = {0.5, 2};
  return c;
}

// job (name, output, threads, memory_limit) and outputs never change a tile; every
// section that shapes one does.
TEST(InputHash, ConfigHashCoversTheSectionsThatShapeTiles) {
  const std::string h = tile_config_hash(base());
  JobConfig c = base();
  c.job.name = "other";
  c.job.output = "/elsewhere";
  c.job.threads = 16;
  c.job.memory_limit = 1 << 30;
  OutputSpec out;
  out.format = "ply";
  out.path = "/x.ply";
  c.outputs.push_back(out);
  EXPECT_EQ(tile_config_hash(c), h);
  const auto differs = [&](auto edit) {
    JobConfig d = base();
    edit(d);
    return tile_config_hash(d) != h;
  };
  EXPECT_TRUE(differs([](JobConfig& d) { d.levels.tolerances = {0.5, 3}; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.levels.horizontal = {1, 9}; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.rules.snap = 1; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.rules.outlier_max_z = 5000; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.rules.on_bad_sample = "fail"; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.tiling.tile_size = 100; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.tiling.halo = 5; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.crs = "EPSG:25833"; }));
  EXPECT_TRUE(differs([](JobConfig& d) { d.terrain[0].band = 2; }));
  EXPECT_TRUE(differs([](JobConfig& d) {
    NetworkInput n;
    n.name = "r";
    n.path = "/data/r.gpkg";
    d.networks.push_back(n);
  }));
}

TEST(InputHash, NetworkPiecesCountToTheBit) {
  NetworkData n;
  n.input.name = "roads";
  Feature f;
  f.fid = 7;
  f.parts.push_back({{{0, 0, 1}, {1, 0, 2}}});
  f.values = {"a"};
  n.layer.features.push_back(f);
  const auto hash = [](const std::vector<NetworkData>& v) {
    Hash64 h = start_input_hash("tile", "cfg", "wkt");
    hash_networks(h, v);
    return h.hex();
  };
  const std::string h0 = hash({n});
  EXPECT_EQ(hash({n}), h0);
  NetworkData m = n;
  m.layer.features[0].parts[0].points[1].z = std::nextafter(2.0, 3.0);  // a z the pre-pass changed
  EXPECT_NE(hash({m}), h0);
  m = n;
  m.layer.features[0].parts[0].clipped_end = true;
  EXPECT_NE(hash({m}), h0);
  m = n;
  m.layer.features[0].values[0] = "b";
  EXPECT_NE(hash({m}), h0);
  Hash64 other = start_input_hash("border", "cfg", "wkt");
  hash_networks(other, {n});
  EXPECT_NE(other.hex(), h0);
}

TEST(InputHash, BorderDataAndTerrain) {
  BorderData b{"V_1_0", {{0, 0, 1}, {0, 5, 2}}, {1, 1}, {0, 2}, "abc"};
  const auto hash = [](const BorderData& x) {
    Hash64 h;
    hash_border(h, x);
    return h.hex();
  };
  const std::string h0 = hash(b);
  BorderData c = b;
  c.min_level[1] = 1;  // another keep-set
  EXPECT_NE(hash(c), h0);
  c = b;
  c.input_hash = "abd";
  EXPECT_NE(hash(c), h0);
  TerrainSamples t;
  t.points = {{1, 2, 3}};
  Hash64 h1, h2;
  hash_terrain(h1, t);
  t.point_flags = {1};
  hash_terrain(h2, t);
  EXPECT_NE(h1.hex(), h2.hex());
}

}  // namespace
}  // namespace tnm
