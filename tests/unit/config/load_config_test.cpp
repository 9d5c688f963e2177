// Tests of the YAML loader: every broken config names FILE:LINE:COL and the key path,
// all problems come in one ConfigError (exit 2), defaults and relative paths, and every
// example in configs/ loads.
#include "config/load_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed afterwards. Holds empty files
// dem.tif and hydro.gpkg, since the loader checks only that inputs exist.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    dir_ = fs::temp_directory_path() /
           ("tnm_config_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    touch("dem.tif");
    touch("hydro.gpkg");
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return dir_; }
  fs::path touch(const fs::path& rel) const {
    fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p).put('\0');
    return p;
  }
  fs::path write(const fs::path& rel, const std::string& text) const {
    fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }

 private:
  fs::path dir_;
};

// The message of the ConfigError that loading `file` must throw ("" if none was thrown).
std::string config_error(const fs::path& file) {
  try {
    load_config(file);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.code(), ExitCode::usage_or_config);
    EXPECT_EQ(static_cast<int>(e.code()), 2);
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for " << file;
  return "";
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The valid minimal config most broken cases start from.
const std::string kTerrain = "terrain: [{path: dem.tif}]\n";
const std::string kLevels = "levels: {tolerances: [1, 2, 4]}\n";
const std::string kBase = kTerrain + kLevels;
const std::string kRoadRiver = kBase +
                               "networks:\n"
                               "  - {name: roads, path: hydro.gpkg, class: road}\n"
                               "  - {name: rivers, path: hydro.gpkg, class: river}\n"
                               "rules:\n";

struct BrokenCase {
  const char* name;
  std::string yaml;
  const char* key;    // key path at fault
  const char* where;  // "LINE:COL"
  const char* what;   // expected part of the message
};

const std::vector<BrokenCase>& broken_cases() {
  static const std::vector<BrokenCase> cases = {
      {"unknown_top_key", kBase + "tilling: {tile_size: 10}\n", "tilling", "3:1",
       "unknown key 'tilling' (expected job, crs, terrain, networks, tiling, levels, rules or outputs); did "
       "you "
       "mean 'tiling'?"},
      {"unknown_job_key", "job: {name: a, thread: 2}\n" + kBase, "job.thread", "1:16",
       "unknown key 'thread' (expected name, output, threads or memory_limit); did you mean 'threads'?"},
      {"duplicate_key", "job: {name: a, name: b}\n" + kBase, "job.name", "1:16", "duplicate key 'name'"},
      {"threads_negative", "job: {threads: -1}\n" + kBase, "job.threads", "1:16",
       "-1 is out of range (expected an integer >= 0"},
      {"threads_string", "job: {threads: two}\n" + kBase, "job.threads", "1:16", "'two' is not an integer"},
      {"threads_quoted", "job: {threads: \"2\"}\n" + kBase, "job.threads", "1:16", "'2' is a quoted string"},
      {"threads_fraction", "job: {threads: 2.5}\n" + kBase, "job.threads", "1:16", "'2.5' is not an integer"},
      {"memory_limit_garbage", "job: {memory_limit: 8GB2}\n" + kBase, "job.memory_limit", "1:21",
       "'8GB2' is not a size (expected a size such as 8GiB"},
      {"memory_limit_unit", "job: {memory_limit: 8 gigs}\n" + kBase, "job.memory_limit", "1:21",
       "is not a size"},
      {"memory_limit_negative", "job: {memory_limit: -1GiB}\n" + kBase, "job.memory_limit", "1:21",
       "is not a size"},
      {"output_is_a_file", "job: {output: dem.tif}\n" + kBase, "job.output", "1:15",
       "exists and is not a directory"},
      {"crs_empty", kBase + "crs: ''\n", "crs", "3:6",
       "empty string (expected auto, EPSG:n, WKT or a PROJ string)"},
      {"crs_map", kBase + "crs: {epsg: 25833}\n", "crs", "3:6", "got a map (expected auto, EPSG:n"},
      {"crs_bare_number", kBase + "crs: 25833\n", "crs", "3:6", "bare number '25833'"},
      {"terrain_missing", kLevels, "terrain", "1:1", "missing (expected a list of terrain inputs"},
      {"terrain_is_a_map", "terrain: {path: dem.tif}\n" + kLevels, "terrain", "1:10",
       "got a map (expected a list of terrain inputs"},
      {"terrain_empty", "terrain: []\n" + kLevels, "terrain", "1:10", "empty list"},
      {"terrain_path_missing", "terrain: [{kind: raster}]\n" + kLevels, "terrain[0].path", "1:11", "missing"},
      {"terrain_file_not_found", "terrain: [{path: nope.tif}]\n" + kLevels, "terrain[0].path", "1:18",
       "file not found: "},
      {"terrain_kind_unknown", "terrain: [{path: dem.tif, kind: grid}]\n" + kLevels, "terrain[0].kind",
       "1:33", "unknown kind 'grid' (expected auto, raster or points)"},
      {"terrain_band_zero", "terrain: [{path: dem.tif, band: 0}]\n" + kLevels, "terrain[0].band", "1:33",
       "0 is out of range (expected a band number >= 1)"},
      {"terrain_nodata_not_number", "terrain: [{path: dem.tif, nodata: none}]\n" + kLevels,
       "terrain[0].nodata", "1:35", "'none' is not a number"},
      {"terrain_unknown_key_block", "terrain:\n  - path: dem.tif\n    bnad: 2\n" + kLevels, "terrain[0].bnad",
       "3:5",
       "unknown key 'bnad' (expected path, kind, layer, band, nodata, z_field or crs); did you mean 'band'?"},
      {"terrain_crs_auto", "terrain: [{path: dem.tif, crs: auto}]\n" + kLevels, "terrain[0].crs", "1:32",
       "'auto' is only for the working crs"},
      {"network_class_unknown",
       kBase + "networks:\n"
               "  - name: rivers\n"
               "    path: hydro.gpkg\n"
               "    class: river\n"
               "  - name: lakes\n"
               "    path: hydro.gpkg\n"
               "    class: lakee\n",
       "networks[1].class", "9:12",
       "unknown class 'lakee' (expected river, lake, road, rail, coast or other)"},
      {"network_name_missing", kBase + "networks: [{path: hydro.gpkg, class: river}]\n", "networks[0].name",
       "3:12", "missing"},
      {"network_path_missing", kBase + "networks: [{name: r, class: river}]\n", "networks[0].path", "3:12",
       "missing"},
      {"network_class_missing", kBase + "networks: [{name: r, path: hydro.gpkg}]\n", "networks[0].class",
       "3:12", "missing (expected river, lake, road, rail, coast or other)"},
      {"network_file_not_found", kBase + "networks: [{name: r, path: roads.gpkg, class: road}]\n",
       "networks[0].path", "3:28", "file not found: "},
      {"network_names_duplicate",
       kBase + "networks:\n  - {name: r, path: hydro.gpkg, class: river}\n  - {name: r, path: hydro.gpkg, "
               "class: lake}\n",
       "networks[1].name", "5:12", "duplicate network name 'r', already used by networks[0]"},
      {"network_name_with_comma", kBase + "networks: [{name: 'a,b', path: hydro.gpkg, class: river}]\n",
       "networks[0].name", "3:19", "has characters other than letters"},
      {"network_z_unknown", kBase + "networks: [{name: r, path: hydro.gpkg, class: river, z: height}]\n",
       "networks[0].z", "3:57", "unknown z source 'height' (expected geometry, attribute or sample)"},
      {"network_z_attribute_without_field",
       kBase + "networks: [{name: l, path: hydro.gpkg, class: lake, z: attribute}]\n", "networks[0].z_field",
       "3:12", "missing (expected the attribute holding the heights"},
      {"network_z_field_without_attribute",
       kBase + "networks: [{name: l, path: hydro.gpkg, class: lake, z_field: hoh}]\n", "networks[0].z_field",
       "3:62", "is only used with z: attribute"},
      {"network_is_a_list", kBase + "networks: [[rivers]]\n", "networks[0]", "3:12",
       "got a list of 1 (expected a map with name, path"},
      {"tile_size_negative", kBase + "tiling: {tile_size: -5}\n", "tiling.tile_size", "3:21",
       "-5 is negative"},
      {"halo_negative", kBase + "tiling: {halo: -1}\n", "tiling.halo", "3:16", "-1 is negative"},
      {"tiling_is_a_list", kBase + "tiling: [5000, 100]\n", "tiling", "3:9",
       "got a list of 2 (expected a map"},
      {"levels_missing", kTerrain, "levels", "1:1", "missing (expected levels.tolerances"},
      {"tolerances_missing", kTerrain + "levels: {horizontal: [1]}\n", "levels.tolerances", "2:9",
       "missing (expected levels.tolerances"},
      {"tolerance_zero", kTerrain + "levels: {tolerances: [0, 2, 4]}\n", "levels.tolerances[0]", "2:23",
       "0 is not > 0"},
      {"tolerance_negative", kTerrain + "levels: {tolerances: [-1, 2]}\n", "levels.tolerances[0]", "2:23",
       "-1 is not > 0"},
      {"tolerances_not_increasing", kTerrain + "levels: {tolerances: [1, 4, 2]}\n", "levels.tolerances[2]",
       "2:29", "2 is not greater than the previous tolerance 4 (expected strictly increasing"},
      {"tolerances_equal", kTerrain + "levels: {tolerances: [1, 1]}\n", "levels.tolerances[1]", "2:26",
       "is not greater than the previous tolerance 1"},
      {"tolerance_not_a_number", kTerrain + "levels: {tolerances: [1, a]}\n", "levels.tolerances[1]", "2:26",
       "'a' is not a number"},
      {"tolerances_is_a_map", kTerrain + "levels: {tolerances: {a: 1}}\n", "levels.tolerances", "2:22",
       "got a map (expected a list of"},
      {"tolerances_empty", kTerrain + "levels: {tolerances: []}\n", "levels.tolerances", "2:22",
       "empty list"},
      {"horizontal_wrong_length", kTerrain + "levels: {tolerances: [1, 2, 4], horizontal: [1, 2]}\n",
       "levels.horizontal", "2:45", "2 values for 3 tolerances"},
      {"horizontal_negative", kTerrain + "levels: {tolerances: [1, 2], horizontal: [1, -2]}\n",
       "levels.horizontal[1]", "2:46", "-2 is negative"},
      {"tolerances_and_target", kTerrain + "levels: {tolerances: [1, 2], target: {percent: [50]}}\n",
       "levels.target", "2:38", "given together with levels.tolerances"},
      {"target_not_decreasing", kTerrain + "levels: {target: {percent: [50, 60]}}\n",
       "levels.target.percent[1]", "2:33", "60 is not less than the previous percentage 50"},
      {"target_out_of_range", kTerrain + "levels: {target: {percent: [100]}}\n", "levels.target.percent[0]",
       "2:29", "100 is out of range (expected a percentage in (0, 100))"},
      {"target_percent_missing", kTerrain + "levels: {target: {share: [50]}}\n", "levels.target.share",
       "2:19", "unknown key 'share' (expected percent)"},
      {"snap_negative", kBase + "rules: {snap: -0.5}\n", "rules.snap", "3:15", "-0.5 is negative"},
      {"monotone_unknown", kBase + "rules: {rivers: {monotone: yes}}\n", "rules.rivers.monotone", "3:28",
       "unknown monotone rule 'yes' (expected off, report or fix)"},
      {"flow_unknown", kBase + "rules: {rivers: {flow: upstream}}\n", "rules.rivers.flow", "3:24",
       "unknown flow direction 'upstream' (expected digitized or auto)"},
      {"drop_interior_not_bool", kBase + "rules: {lakes: {drop_interior: maybe}}\n",
       "rules.lakes.drop_interior", "3:32", "got 'maybe' (expected true or false)"},
      {"on_bad_feature_unknown", kBase + "rules: {on_bad_feature: ignore}\n", "rules.on_bad_feature", "3:25",
       "unknown value 'ignore' (expected fail or skip)"},
      {"on_bad_sample_unknown", kBase + "rules: {on_bad_sample: warn}\n", "rules.on_bad_sample", "3:24",
       "unknown value 'warn' (expected fail or skip)"},
      {"outliers_true", kBase + "rules: {outliers: true}\n", "rules.outliers", "3:19",
       "got true (expected off, or a map with min_z and max_z"},
      {"outliers_unknown_key", kBase + "rules: {outliers: {min: -5}}\n", "rules.outliers.min", "3:20",
       "unknown key 'min' (expected min_z or max_z)"},
      {"outliers_not_a_number", kBase + "rules: {outliers: {max_z: high}}\n", "rules.outliers.max_z", "3:27",
       "'high' is not a number"},
      {"outliers_reversed", kBase + "rules: {outliers: {min_z: 100, max_z: 10}}\n", "rules.outliers.max_z", "3:39",
       "max_z 10 is not greater than min_z 100 (expected min_z < max_z)"},
      {"outliers_max_below_default_min", kBase + "rules: {outliers: {max_z: -20000}}\n", "rules.outliers.max_z",
       "3:27", "max_z -20000 is not greater than min_z -11000"},
      {"bridge_not_a_pair", kRoadRiver + "  bridges: [[road, river, road]]\n", "rules.bridges[0]", "7:13",
       "got a list of 3 (expected a pair [upper, lower]"},
      {"bridge_scalar", kRoadRiver + "  bridges: [road]\n", "rules.bridges[0]", "7:13",
       "got 'road' (expected a pair"},
      {"bridge_unused_class", kRoadRiver + "  bridges: [[rail, river]]\n", "rules.bridges[0]", "7:14",
       "class 'rail' is not used by any network (expected a class of a configured network: road or river)"},
      {"bridge_unknown_class", kRoadRiver + "  bridges: [[road, creek]]\n", "rules.bridges[0]", "7:20",
       "unknown class 'creek' (expected river, lake, road, rail, coast or other)"},
      {"bridge_contradiction", kRoadRiver + "  bridges: [[road, river], [river, road]]\n", "rules.bridges[1]",
       "7:28", "contradicts rules.bridges[0]"},
      {"bridge_without_networks", kBase + "rules: {bridges: [[road, river]]}\n", "rules.bridges[0]", "3:20",
       "class 'road' is not used by any network"},
      {"output_format_unknown", kBase + "outputs: [{format: las}]\n", "outputs[0].format", "3:20",
       "unknown format 'las' (expected ply, obj, gpkg, glb, landxml, geotiff, geojson or tiles3d)"},
      {"output_format_missing", kBase + "outputs: [{level: 0}]\n", "outputs[0].format", "3:11", "missing"},
      {"output_level_too_high", kBase + "outputs: [{format: ply, level: 4}]\n", "outputs[0].level", "3:32",
       "4 is out of range (expected a level 0..3, 0 = coarsest; this job has 4 levels)"},
      {"output_level_negative", kBase + "outputs: [{format: ply, level: -1}]\n", "outputs[0].level", "3:32",
       "-1 is out of range"},
      {"output_unknown_key", kBase + "outputs: [{format: ply, file: a.ply}]\n", "outputs[0].file", "3:25",
       "unknown key 'file' (expected format, level or path)"},
      {"outputs_is_a_map", kBase + "outputs: {format: ply}\n", "outputs", "3:10",
       "got a map (expected a list"},
      {"outputs_duplicate", kBase + "outputs: [{format: ply, path: a.ply}, {format: obj, path: a.ply}]\n",
       "outputs[1]", "3:39", "writes the same path as outputs[0]"},
      {"top_is_a_list", "- terrain\n- levels\n", "config", "1:1",
       "got a list of 2 (expected a map with job, crs"},
      {"empty_file", "# nothing here\n", "config", "1:1", "empty file"},
  };
  return cases;
}

class BrokenConfig : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenConfig, ReportsFileLineColumnKeyAndWhat) {
  const BrokenCase& c = GetParam();
  TempDir dir;
  fs::path file = dir.write("job.yaml", c.yaml);
  std::string msg = config_error(file);
  std::string prefix = file.string() + ":" + c.where + ": " + c.key + ": ";
  bool found = false;
  for (const std::string& line : lines(msg))
    if (line.rfind(prefix, 0) == 0 && line.find(c.what) != std::string::npos) found = true;
  EXPECT_TRUE(found) << "expected a line starting with\n  " << prefix << "\ncontaining\n  " << c.what
                     << "\ngot:\n"
                     << msg;
}

INSTANTIATE_TEST_SUITE_P(Table, BrokenConfig, ::testing::ValuesIn(broken_cases()),
                         [](const ::testing::TestParamInfo<BrokenCase>& info) { return info.param.name; });

TEST(LoadConfig, TableHasAtLeastThirtyCases) { EXPECT_GE(broken_cases().size(), 30u); }

TEST(LoadConfig, FileNotFoundNamesTheAbsolutePath) {
  TempDir dir;
  fs::path file = dir.write("job.yaml", "terrain: [{path: sub/nope.tif}]\n" + kLevels);
  std::string msg = config_error(file);
  EXPECT_NE(msg.find("terrain[0].path: file not found: " + (dir.path() / "sub/nope.tif").string()),
            std::string::npos)
      << msg;
}

TEST(LoadConfig, ReportsEveryProblemInOneErrorInFileOrder) {
  TempDir dir;
  fs::path file = dir.write("job.yaml",
                            "job: {threads: -2}\n"                             // 1
                            "terrain: [{path: dem.tif}]\n"                     // 2
                            "networks:\n"                                      // 3
                            "  - {name: r, path: hydro.gpkg, class: lakee}\n"  // 4
                            "levels: {tolerances: [4, 2]}\n");                 // 5
  std::string msg = config_error(file);
  auto got = lines(msg);
  ASSERT_EQ(got.size(), 3u) << msg;
  EXPECT_EQ(got[0].rfind(file.string() + ":1:16: job.threads: ", 0), 0u) << msg;
  EXPECT_EQ(got[1].rfind(file.string() + ":4:40: networks[0].class: unknown class 'lakee'", 0), 0u) << msg;
  EXPECT_EQ(got[2].rfind(file.string() + ":5:26: levels.tolerances[1]: ", 0), 0u) << msg;
}

TEST(LoadConfig, BadClassDoesNotCauseFollowUpBridgeErrors) {
  TempDir dir;
  fs::path file = dir.write("job.yaml", kBase +
                                            "networks: [{name: r, path: hydro.gpkg, class: rivr}]\n"
                                            "rules: {bridges: [[river, river]]}\n");
  auto got = lines(config_error(file));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NE(got[0].find("networks[0].class: unknown class 'rivr'"), std::string::npos) << got[0];
}

TEST(LoadConfig, YamlSyntaxErrorHasLineAndColumn) {
  TempDir dir;
  fs::path file = dir.write("job.yaml", "terrain: [{path: dem.tif}\nlevels: {tolerances: [1]}\n");
  std::string msg = config_error(file);
  EXPECT_EQ(msg.rfind(file.string() + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find(": YAML syntax error: "), std::string::npos) << msg;
  fs::path file2 = dir.write("bad.yaml", "job: {name: a}\nlevels: a: b\n");
  std::string msg2 = config_error(file2);
  EXPECT_EQ(msg2.rfind(file2.string() + ":2:", 0), 0u) << msg2;
  EXPECT_NE(msg2.find("YAML syntax error"), std::string::npos) << msg2;
}

TEST(LoadConfig, MissingConfigFileIsAConfigError) {
  TempDir dir;
  std::string msg = config_error(dir.path() / "absent.yaml");
  EXPECT_NE(msg.find("absent.yaml: config file not found"), std::string::npos) << msg;
}

TEST(LoadConfig, DefaultsApplyWhenKeysAreMissing) {
  TempDir dir;
  fs::path file = dir.write("job.yaml", kTerrain +
                                            "networks: [{name: rivers, path: hydro.gpkg, class: river}]\n"
                                            "levels: {tolerances: [1, 2]}\n"
                                            "outputs: [{format: ply}]\n");
  JobConfig cfg = load_config(file);
  const JobConfig def;
  EXPECT_EQ(cfg.job.name, def.job.name);
  EXPECT_EQ(cfg.job.output, dir.path() / def.job.output);
  EXPECT_EQ(cfg.job.threads, def.job.threads);
  EXPECT_EQ(cfg.job.memory_limit, def.job.memory_limit);
  EXPECT_EQ(cfg.crs, def.crs);
  ASSERT_EQ(cfg.terrain.size(), 1u);
  const TerrainInput t_def;
  EXPECT_EQ(cfg.terrain[0].kind, t_def.kind);
  EXPECT_EQ(cfg.terrain[0].band, t_def.band);
  EXPECT_FALSE(cfg.terrain[0].nodata.has_value());
  EXPECT_EQ(cfg.terrain[0].layer, t_def.layer);
  EXPECT_EQ(cfg.terrain[0].z_field, t_def.z_field);
  EXPECT_EQ(cfg.terrain[0].crs, t_def.crs);
  ASSERT_EQ(cfg.networks.size(), 1u);
  const NetworkInput n_def;
  EXPECT_EQ(cfg.networks[0].z, n_def.z);
  EXPECT_EQ(cfg.networks[0].layer, n_def.layer);
  EXPECT_EQ(cfg.networks[0].where, n_def.where);
  EXPECT_EQ(cfg.networks[0].crs, n_def.crs);
  EXPECT_EQ(cfg.tiling.tile_size, def.tiling.tile_size);
  EXPECT_EQ(cfg.tiling.halo, def.tiling.halo);
  EXPECT_TRUE(cfg.levels.horizontal.empty());
  EXPECT_TRUE(cfg.levels.target_percent.empty());
  EXPECT_EQ(cfg.num_levels(), 3u);
  EXPECT_EQ(cfg.rules.snap, def.rules.snap);
  EXPECT_EQ(cfg.rules.lakes_drop_interior, def.rules.lakes_drop_interior);
  EXPECT_EQ(cfg.rules.rivers_monotone, def.rules.rivers_monotone);
  EXPECT_EQ(cfg.rules.rivers_flow, def.rules.rivers_flow);
  EXPECT_TRUE(cfg.rules.bridges.empty());
  EXPECT_EQ(cfg.rules.on_bad_feature, def.rules.on_bad_feature);
  EXPECT_EQ(cfg.rules.on_bad_sample, def.rules.on_bad_sample);
  ASSERT_EQ(cfg.outputs.size(), 1u);
  EXPECT_FALSE(cfg.outputs[0].level.has_value());
  EXPECT_TRUE(cfg.outputs[0].path.empty());
}

TEST(LoadConfig, EmptySectionsMeanDefaults) {
  TempDir dir;
  fs::path file = dir.write("job.yaml", "job:\ntiling:\nrules:\nnetworks:\noutputs:\n" + kBase);
  JobConfig cfg = load_config(file);
  EXPECT_EQ(cfg.job.name, JobConfig{}.job.name);
  EXPECT_TRUE(cfg.networks.empty());
  EXPECT_TRUE(cfg.outputs.empty());
}

TEST(LoadConfig, EveryKeyIsRead) {
  TempDir dir;
  dir.touch("pts.csv");
  fs::path file = dir.write("job.yaml", R"(
job: {name: full, output: store, threads: 3, memory_limit: 1.5KiB}
crs: EPSG:25833
terrain:
  - {path: dem.tif, kind: raster, band: 2, nodata: -9999, crs: EPSG:4326}
  - {path: pts.csv, kind: points, layer: pts, z_field: z}
networks:
  - {name: rivers, path: hydro.gpkg, layer: rivers, class: river, z: sample}
  - {name: lakes, path: hydro.gpkg, layer: lakes, class: lake, z: attribute, z_field: hoh}
  - {name: roads, path: hydro.gpkg, layer: roads, class: road, z: geometry, where: "kind = 'a'", crs: "+proj=utm +zone=33"}
tiling: {tile_size: 5000, halo: 100}
levels: {tolerances: [0.5, 2, 8, 32], horizontal: [1, 4, 16, 64]}
rules:
  snap: 0.25
  lakes: {drop_interior: yes}
  rivers: {monotone: report, flow: digitized}
  bridges: [[road, river], [road, lake]]
  on_bad_feature: skip
  on_bad_sample: fail
outputs:
  - {format: gpkg, level: 0}
  - {format: ply, level: 4, path: out.ply}
  - {format: tiles3d, path: /tmp/tiles}
)");
  JobConfig cfg = load_config(file);
  EXPECT_EQ(cfg.file, file);
  EXPECT_EQ(cfg.job.name, "full");
  EXPECT_EQ(cfg.job.output, dir.path() / "store");
  EXPECT_EQ(cfg.job.threads, 3);
  EXPECT_EQ(cfg.job.memory_limit, 1536u);
  EXPECT_EQ(cfg.crs, "EPSG:25833");
  ASSERT_EQ(cfg.terrain.size(), 2u);
  EXPECT_EQ(cfg.terrain[0].path, dir.path() / "dem.tif");
  EXPECT_EQ(cfg.terrain[0].kind, "raster");
  EXPECT_EQ(cfg.terrain[0].band, 2);
  EXPECT_EQ(cfg.terrain[0].nodata, -9999.0);
  EXPECT_EQ(cfg.terrain[0].crs, "EPSG:4326");
  EXPECT_EQ(cfg.terrain[1].kind, "points");
  EXPECT_EQ(cfg.terrain[1].layer, "pts");
  EXPECT_EQ(cfg.terrain[1].z_field, "z");
  ASSERT_EQ(cfg.networks.size(), 3u);
  EXPECT_EQ(cfg.networks[0].name, "rivers");
  EXPECT_EQ(cfg.networks[0].cls, NetworkClass::river);
  EXPECT_EQ(cfg.networks[0].z, ZSource::sample);
  EXPECT_EQ(cfg.networks[1].cls, NetworkClass::lake);
  EXPECT_EQ(cfg.networks[1].z, ZSource::attribute);
  EXPECT_EQ(cfg.networks[1].z_field, "hoh");
  EXPECT_EQ(cfg.networks[2].cls, NetworkClass::road);
  EXPECT_EQ(cfg.networks[2].z, ZSource::geometry);
  EXPECT_EQ(cfg.networks[2].layer, "roads");
  EXPECT_EQ(cfg.networks[2].where, "kind = 'a'");
  EXPECT_EQ(cfg.networks[2].crs, "+proj=utm +zone=33");
  EXPECT_EQ(cfg.tiling.tile_size, 5000);
  EXPECT_EQ(cfg.tiling.halo, 100);
  EXPECT_EQ(cfg.levels.tolerances, (std::vector<double>{0.5, 2, 8, 32}));
  EXPECT_EQ(cfg.levels.horizontal, (std::vector<double>{1, 4, 16, 64}));
  EXPECT_EQ(cfg.num_levels(), 5u);
  EXPECT_EQ(cfg.rules.snap, 0.25);
  EXPECT_TRUE(cfg.rules.lakes_drop_interior);
  EXPECT_EQ(cfg.rules.rivers_monotone, MonotoneRule::report);
  EXPECT_EQ(cfg.rules.rivers_flow, FlowDirection::digitized);
  using P = std::pair<NetworkClass, NetworkClass>;
  EXPECT_EQ(cfg.rules.bridges, (std::vector<P>{{NetworkClass::road, NetworkClass::river},
                                               {NetworkClass::road, NetworkClass::lake}}));
  EXPECT_EQ(cfg.rules.on_bad_feature, "skip");
  EXPECT_EQ(cfg.rules.on_bad_sample, "fail");
  ASSERT_EQ(cfg.outputs.size(), 3u);
  EXPECT_EQ(cfg.outputs[0].format, "gpkg");
  EXPECT_EQ(cfg.outputs[0].level, 0);
  EXPECT_EQ(cfg.outputs[1].level, 4);
  EXPECT_EQ(cfg.outputs[1].path, dir.path() / "out.ply");
  EXPECT_EQ(cfg.outputs[2].path, fs::path("/tmp/tiles"));
}

TEST(LoadConfig, TargetPercentInsteadOfTolerances) {
  TempDir dir;
  fs::path file =
      dir.write("job.yaml", kTerrain +
                                "levels: {target: {percent: [50, 25, 10]}, horizontal: [2, 4, 8]}\n"
                                "outputs: [{format: ply, level: 3}]\n");
  JobConfig cfg = load_config(file);
  EXPECT_TRUE(cfg.levels.tolerances.empty());
  EXPECT_EQ(cfg.levels.target_percent, (std::vector<double>{50, 25, 10}));
  EXPECT_EQ(cfg.levels.horizontal, (std::vector<double>{2, 4, 8}));
  EXPECT_EQ(cfg.num_levels(), 4u);
}

TEST(LoadConfig, OutlierRange) {
  TempDir dir;
  JobConfig def;
  EXPECT_TRUE(def.rules.outliers);
  EXPECT_EQ(def.rules.outlier_min_z, -11000);
  EXPECT_EQ(def.rules.outlier_max_z, 9000);
  JobConfig cfg = load_config(dir.write("a.yaml", kBase + "rules: {outliers: {min_z: -500}}\n"));
  EXPECT_TRUE(cfg.rules.outliers);
  EXPECT_EQ(cfg.rules.outlier_min_z, -500);
  EXPECT_EQ(cfg.rules.outlier_max_z, 9000);
  cfg = load_config(dir.write("b.yaml", kBase + "rules: {outliers: off}\n"));
  EXPECT_FALSE(cfg.rules.outliers);
  cfg = load_config(dir.write("c.yaml", kBase + "rules:\n  outliers:\n    min_z: 0\n    max_z: 2500.5\n"));
  EXPECT_EQ(cfg.rules.outlier_min_z, 0);
  EXPECT_EQ(cfg.rules.outlier_max_z, 2500.5);
}

TEST(LoadConfig, MemoryLimitSizes) {
  const std::pair<const char*, std::uint64_t> cases[] = {
      {"8GiB", 8ull << 30},   {"512MiB", 512ull << 20}, {"512 MiB", 512ull << 20},
      {"2GB", 2000000000ull}, {"4096", 4096},           {"100B", 100},
      {"1.5KiB", 1536},       {"3tib", 3ull << 40},     {"0", 0},
      {"10kB", 10000}};
  for (const auto& [text, bytes] : cases) {
    TempDir dir;
    fs::path file = dir.write("job.yaml", "job: {memory_limit: " + std::string(text) + "}\n" + kBase);
    EXPECT_EQ(load_config(file).job.memory_limit, bytes) << text;
  }
}

TEST(LoadConfig, RelativePathsResolveAgainstTheConfigDirectory) {
  TempDir dir;
  fs::path dem = dir.touch("data/dem.tif");
  fs::path abs_roads = dir.touch("elsewhere/roads.gpkg");
  fs::path file = dir.write("cfg/sub/job.yaml",
                            "job: {output: ../out/job1}\n"
                            "terrain: [{path: ../../data/dem.tif}]\n"
                            "networks:\n"
                            "  - {name: roads, path: " +
                                abs_roads.string() +
                                ", class: road}\n"
                                "  - {name: pg, path: 'PG:dbname=gis', class: road}\n"
                                "  - {name: zip, path: /vsizip/x.zip/a.shp, class: road}\n"
                                "levels: {tolerances: [1]}\n"
                                "outputs: [{format: ply, path: exports/a.ply}]\n");
  // Load through a path relative to the working directory, too.
  fs::path rel = fs::relative(file, fs::current_path());
  for (const fs::path& f : {file, rel}) {
    JobConfig cfg = load_config(f);
    EXPECT_TRUE(cfg.file.is_absolute()) << cfg.file;
    EXPECT_EQ(cfg.file, file);
    EXPECT_EQ(cfg.job.output, dir.path() / "cfg/out/job1");
    EXPECT_EQ(cfg.terrain[0].path, dem);
    EXPECT_EQ(cfg.networks[0].path, abs_roads);
    EXPECT_EQ(cfg.networks[1].path, fs::path("PG:dbname=gis"));  // GDAL connection: kept, not checked
    EXPECT_EQ(cfg.networks[2].path, fs::path("/vsizip/x.zip/a.shp"));
    EXPECT_EQ(cfg.outputs[0].path, dir.path() / "cfg/sub/exports/a.ply");
  }
}

// Every example in configs/ loads. national.yaml is a template over files a user would
// have: its only problems are missing inputs, and with those files present it loads.
TEST(LoadConfig, EveryExampleConfigLoads) {
  const fs::path configs = fs::path(TNM_SOURCE_DIR) / "configs";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(configs))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 5u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    if (f.filename() == "national.yaml") {
      std::string msg = config_error(f);
      auto problems = lines(msg);
      EXPECT_FALSE(problems.empty());
      TempDir dir;
      fs::copy_file(f, dir.path() / "national.yaml");
      const std::string marker = "file not found: ";
      for (const std::string& line : problems) {
        auto at = line.find(marker);
        ASSERT_NE(at, std::string::npos)
            << "national.yaml has a problem other than a missing input: " << line;
        fs::path missing = line.substr(at + marker.size());
        dir.touch(fs::relative(missing, configs));
      }
      JobConfig cfg = load_config(dir.path() / "national.yaml");
      EXPECT_EQ(cfg.num_levels(), 5u);
      EXPECT_GE(cfg.networks.size(), 4u);
      EXPECT_FALSE(cfg.rules.bridges.empty());
      continue;
    }
    JobConfig cfg;
    ASSERT_NO_THROW(cfg = load_config(f));
    EXPECT_FALSE(cfg.terrain.empty());
    for (const TerrainInput& t : cfg.terrain) EXPECT_TRUE(fs::exists(t.path)) << t.path;
    // Every example writes into the repository's out/ (gitignored).
    EXPECT_EQ(cfg.job.output.parent_path(), fs::path(TNM_SOURCE_DIR).lexically_normal() / "out")
        << cfg.job.output;
  }
}

// configs/README.md stays true to the code: its overview config loads, and its error
// example gives exactly the messages it shows.
std::vector<std::string> fenced_blocks(const fs::path& markdown) {
  std::ifstream in(markdown);
  std::vector<std::string> blocks;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      if (!inside) blocks.emplace_back();
      inside = !inside;
    } else if (inside) {
      blocks.back() += line + "\n";
    }
  }
  return blocks;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

TEST(LoadConfig, ReadmeOverviewLoads) {
  auto blocks = fenced_blocks(fs::path(TNM_SOURCE_DIR) / "configs/README.md");
  auto overview = std::find_if(blocks.begin(), blocks.end(), [](const std::string& b) {
    return b.find("memory_limit: 8GiB") != std::string::npos;
  });
  ASSERT_NE(overview, blocks.end());
  TempDir dir;
  dir.touch("roads.gpkg");
  JobConfig cfg = load_config(dir.write("overview.yaml", *overview));
  EXPECT_EQ(cfg.num_levels(), 5u);
  EXPECT_EQ(cfg.networks.size(), 4u);
  EXPECT_EQ(cfg.rules.bridges.size(), 2u);
  EXPECT_EQ(cfg.job.memory_limit, 8ull << 30);
}

TEST(LoadConfig, ReadmeErrorExampleMatchesTheCode) {
  auto blocks = fenced_blocks(fs::path(TNM_SOURCE_DIR) / "configs/README.md");
  auto example = std::find_if(blocks.begin(), blocks.end(), [](const std::string& b) {
    return b.find("  thread: 4") != std::string::npos;
  });
  ASSERT_NE(example, blocks.end());
  ASSERT_LT(std::distance(blocks.begin(), example) + 2, static_cast<std::ptrdiff_t>(blocks.size()));
  TempDir dir;
  // The README shows the file as "demo.yaml" and the missing input under /data/jobs.
  auto shown = [&](const std::string& msg) {
    return replace_all(replace_all(msg, (dir.path() / "demo.yaml").string(), "demo.yaml"),
                       dir.path().string(), "/data/jobs") +
           "\n";
  };
  EXPECT_EQ(shown(config_error(dir.write("demo.yaml", *example))), example[1]);
  std::string fixed = replace_all(*example, "lakee", "lake");
  std::string msg = shown(config_error(dir.write("demo.yaml", fixed)));
  EXPECT_NE(msg.find(example[2]), std::string::npos) << msg << "\nshould contain\n" << example[2];
}

TEST(LoadConfig, DemoConfigIsTheRockiesJob) {
  JobConfig cfg = load_config(fs::path(TNM_SOURCE_DIR) / "configs/demo.yaml");
  EXPECT_EQ(cfg.job.name, "demo");
  EXPECT_EQ(cfg.crs, "auto");
  ASSERT_EQ(cfg.terrain.size(), 1u);
  EXPECT_EQ(cfg.terrain[0].path,
            (fs::path(TNM_SHARED_DATA) / "rockies_north_prism_dem.tif").lexically_normal());
  ASSERT_EQ(cfg.networks.size(), 3u);
  EXPECT_EQ(cfg.networks[0].cls, NetworkClass::river);
  EXPECT_EQ(cfg.networks[1].cls, NetworkClass::lake);
  EXPECT_EQ(cfg.networks[2].cls, NetworkClass::other);
  EXPECT_EQ(cfg.tiling.tile_size, 250000);
  EXPECT_EQ(cfg.num_levels(), 5u);
  EXPECT_EQ(cfg.rules.snap, 500);
  EXPECT_EQ(cfg.rules.rivers_monotone, MonotoneRule::fix);
  ASSERT_EQ(cfg.outputs.size(), 2u);
}

}  // namespace
}  // namespace tnm
