// config_to_yaml writes a config that load_config reads back to the same JobConfig.
#include "config/config_to_yaml.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "config/load_config.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;

void expect_same(const JobConfig& a, const JobConfig& b) {
  EXPECT_EQ(a.job.name, b.job.name);
  EXPECT_EQ(a.job.output, b.job.output);
  EXPECT_EQ(a.job.threads, b.job.threads);
  EXPECT_EQ(a.job.memory_limit, b.job.memory_limit);
  EXPECT_EQ(a.crs, b.crs);
  ASSERT_EQ(a.terrain.size(), b.terrain.size());
  for (std::size_t i = 0; i < a.terrain.size(); ++i) {
    const TerrainInput &x = a.terrain[i], &y = b.terrain[i];
    EXPECT_EQ(x.path, y.path);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.layer, y.layer);
    EXPECT_EQ(x.band, y.band);
    EXPECT_EQ(x.nodata, y.nodata);
    EXPECT_EQ(x.z_field, y.z_field);
    EXPECT_EQ(x.crs, y.crs);
  }
  ASSERT_EQ(a.networks.size(), b.networks.size());
  for (std::size_t i = 0; i < a.networks.size(); ++i) {
    const NetworkInput &x = a.networks[i], &y = b.networks[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.path, y.path);
    EXPECT_EQ(x.layer, y.layer);
    EXPECT_EQ(x.cls, y.cls);
    EXPECT_EQ(x.z, y.z);
    EXPECT_EQ(x.z_field, y.z_field);
    EXPECT_EQ(x.where, y.where);
    EXPECT_EQ(x.crs, y.crs);
  }
  EXPECT_EQ(a.tiling.tile_size, b.tiling.tile_size);
  EXPECT_EQ(a.tiling.halo, b.tiling.halo);
  EXPECT_EQ(a.levels.tolerances, b.levels.tolerances);
  EXPECT_EQ(a.levels.horizontal, b.levels.horizontal);
  EXPECT_EQ(a.levels.target_percent, b.levels.target_percent);
  EXPECT_EQ(a.rules.snap, b.rules.snap);
  EXPECT_EQ(a.rules.lakes_drop_interior, b.rules.lakes_drop_interior);
  EXPECT_EQ(a.rules.rivers_monotone, b.rules.rivers_monotone);
  EXPECT_EQ(a.rules.rivers_flow, b.rules.rivers_flow);
  EXPECT_EQ(a.rules.bridges, b.rules.bridges);
  EXPECT_EQ(a.rules.on_bad_feature, b.rules.on_bad_feature);
  EXPECT_EQ(a.rules.on_bad_sample, b.rules.on_bad_sample);
  EXPECT_EQ(a.rules.outliers, b.rules.outliers);
  if (a.rules.outliers) {  // the range means nothing with outliers: off
    EXPECT_EQ(a.rules.outlier_min_z, b.rules.outlier_min_z);
    EXPECT_EQ(a.rules.outlier_max_z, b.rules.outlier_max_z);
  }
  ASSERT_EQ(a.outputs.size(), b.outputs.size());
  for (std::size_t i = 0; i < a.outputs.size(); ++i) {
    EXPECT_EQ(a.outputs[i].format, b.outputs[i].format);
    EXPECT_EQ(a.outputs[i].level, b.outputs[i].level);
    EXPECT_EQ(a.outputs[i].path, b.outputs[i].path);
  }
}

class Scratch {
 public:
  Scratch() : dir_(fs::temp_directory_path() / ("tnm_config_yaml_test_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

// Loads text written in `from`, writes it back, loads that from another directory.
void round_trip(const JobConfig& original, const Scratch& s) {
  std::string text = config_to_yaml(original);
  JobConfig again = load_config(s.write("effective.yaml", text));
  expect_same(original, again);
  EXPECT_EQ(config_to_yaml(again), text);  // a fixed point: same config, same bytes
}

TEST(ConfigToYaml, ExampleConfigsRoundTrip) {
  Scratch s;
  for (const char* name : {"demo.yaml", "ci-smoke.yaml", "points.yaml", "volcano.yaml"}) {
    SCOPED_TRACE(name);
    round_trip(load_config(fs::path(TNM_SOURCE_DIR) / "configs" / name), s);
  }
}

TEST(ConfigToYaml, EveryFieldAndAwkwardStringsRoundTrip) {
  Scratch s;
  std::ofstream(s.path() / "dem.tif").put('\0');
  std::ofstream(s.path() / "hy \"dro\".gpkg").put('\0');
  fs::path file = s.write("job.yaml", R"(
job: {name: "job: 'x' #1", output: "store dir", threads: 7, memory_limit: 3GiB}
crs: "LOCAL_CS[\"a \\\"b\\\"\",UNIT[\"metre\",1]]"
terrain:
  - {path: dem.tif, kind: raster, layer: l, band: 3, nodata: -3.4028234663852886e+38, z_field: h, crs: EPSG:4326}
networks:
  - {name: r-1, path: "hy \"dro\".gpkg", layer: "a\tb", class: river, z: attribute, z_field: zz,
     where: "name = 'x\ny'", crs: "+proj=utm +zone=33"}
  - {name: rd, path: dem.tif, class: road, z: geometry}
tiling: {tile_size: 0.1, halo: 1e-7}
levels: {target: {percent: [66.6, 33.3, 0.5]}, horizontal: [0.3, 1, 2]}
rules:
  snap: 0
  lakes: {drop_interior: true}
  rivers: {monotone: off, flow: digitized}
  bridges: [[road, river]]
  on_bad_feature: skip
  on_bad_sample: fail
  outliers: {min_z: -0.125, max_z: 1e5}
outputs: [{format: glb, level: 3, path: a.glb}, {format: tiles3d}]
)");
  JobConfig cfg = load_config(file);
  EXPECT_EQ(cfg.job.name, "job: 'x' #1");
  EXPECT_EQ(cfg.networks[0].where, "name = 'x\ny'");
  EXPECT_EQ(cfg.rules.outlier_max_z, 1e5);
  round_trip(cfg, s);
  cfg.rules.outliers = false;
  round_trip(cfg, s);
}

}  // namespace
}  // namespace tnm
