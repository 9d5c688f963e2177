#include "store/manifest.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

Manifest sample_manifest() {
  Manifest m;
  m.tnm_version = "0.1.0";
  m.job_name = "demo";
  m.crs_wkt = "PROJCRS[\"WGS 84 / UTM zone 33N\"]";
  m.crs_name = "WGS 84 / UTM zone 33N (EPSG:32633)";
  m.config_hash = "0123456789abcdef";
  m.levels = {{0, 8, 16, 1200, 2300, 140, 7.99, 2.5},
              {1, 0.1, 1, 98765432109ull, 197530864000ull, 5000, 0.0999, 0.03}};
  m.tiles = {{0, 0, "tiles/0_0.tnt", 0xFFFFFFFFu, 123456789012ull, "aa55"},
             {1, 0, "tiles/1_0.tnt", 7, 99, "bb66"}};
  m.networks = {"rivers", "lakes", "roads"};
  m.summary = {{"samples", 1234567}, {"links", 42}, {"bridges", 3}};
  return m;
}

void expect_same(const Manifest& a, const Manifest& b) {
  EXPECT_EQ(a.format_version, b.format_version);
  EXPECT_EQ(a.tnm_version, b.tnm_version);
  EXPECT_EQ(a.job_name, b.job_name);
  EXPECT_EQ(a.crs_wkt, b.crs_wkt);
  EXPECT_EQ(a.crs_name, b.crs_name);
  EXPECT_EQ(a.config_hash, b.config_hash);
  ASSERT_EQ(a.levels.size(), b.levels.size());
  for (std::size_t i = 0; i < a.levels.size(); ++i) {
    const auto &x = a.levels[i], &y = b.levels[i];
    EXPECT_EQ(x.level, y.level);
    EXPECT_EQ(x.tolerance, y.tolerance);
    EXPECT_EQ(x.horizontal, y.horizontal);
    EXPECT_EQ(x.vertices, y.vertices);
    EXPECT_EQ(x.triangles, y.triangles);
    EXPECT_EQ(x.link_vertices, y.link_vertices);
    EXPECT_EQ(x.max_error, y.max_error);
    EXPECT_EQ(x.rmse, y.rmse);
  }
  ASSERT_EQ(a.tiles.size(), b.tiles.size());
  for (std::size_t i = 0; i < a.tiles.size(); ++i) {
    const auto &x = a.tiles[i], &y = b.tiles[i];
    EXPECT_EQ(x.col, y.col);
    EXPECT_EQ(x.row, y.row);
    EXPECT_EQ(x.file, y.file);
    EXPECT_EQ(x.crc32, y.crc32);
    EXPECT_EQ(x.bytes, y.bytes);
    EXPECT_EQ(x.input_hash, y.input_hash);
  }
  EXPECT_EQ(a.networks, b.networks);
  EXPECT_EQ(a.summary, b.summary);
  EXPECT_EQ(a.tiling, b.tiling);
  EXPECT_EQ(a.borders, b.borders);
}

// A 3 x 2 tiling of 5000 m tiles whose east and north edges are short (the domain is
// 14 000 x 7 500 m), with all its borders: vertical V_c_r for c = 0..3, r = 0..1 and
// horizontal H_c_r for c = 0..2, r = 0..2.
Manifest tiled_manifest() {
  Manifest m = sample_manifest();
  m.tiling = ManifestTiling{600000.5, 5100000.25, 5000, 5000, 614000.5, 5107500.25, 3, 2};
  m.tiles.clear();
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) {
      const std::string name = std::to_string(c) + "_" + std::to_string(r);
      m.tiles.push_back({c, r, "tiles/" + name + ".tnt", 1000u + c + 10 * r, 4096u, "t" + name});
    }
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c <= 3; ++c) {
      const std::string name = "V_" + std::to_string(c) + "_" + std::to_string(r);
      m.borders.push_back({name, "borders/" + name + ".tnb", 0xFFFF0000u + c + 10 * r, "b" + name});
    }
  for (int r = 0; r <= 2; ++r)
    for (int c = 0; c < 3; ++c) {
      const std::string name = "H_" + std::to_string(c) + "_" + std::to_string(r);
      m.borders.push_back({name, "borders/" + name + ".tnb", 7u + c + 10 * r, "b" + name});
    }
  return m;
}

std::string error_of(const auto& fn) {
  try {
    fn();
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return "(no error)";
}

class ManifestFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tnm_manifest_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(Manifest, JsonRoundTripIsExact) {
  const Manifest m = sample_manifest();
  expect_same(manifest_from_json(to_json(m), "m"), m);
  // Through text too (doubles such as 0.1 and 7.99 must come back bit-exact).
  expect_same(manifest_from_json(nlohmann::json::parse(to_json(m).dump(2)), "m"), m);
}

TEST(Manifest, MissingKeysAreAllNamed) {
  nlohmann::json j = to_json(sample_manifest());
  j.erase("tiles");
  j.erase("crs_wkt");
  j["levels"][1].erase("rmse");
  const std::string msg = error_of([&] { manifest_from_json(j, "out/manifest.json"); });
  EXPECT_THAT(msg, HasSubstr("out/manifest.json: manifest is missing keys"));
  EXPECT_THAT(msg, HasSubstr("crs_wkt"));
  EXPECT_THAT(msg, HasSubstr("levels[1].rmse"));
  EXPECT_THAT(msg, HasSubstr("tiles"));
}

TEST(Manifest, WrongTypesAreNamed) {
  nlohmann::json j = to_json(sample_manifest());
  j["tiles"][0]["bytes"] = "many";
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("m.json: key tiles[0].bytes must be an integer"));
  j = to_json(sample_manifest());
  j["tiles"][1]["crc32"] = 1ull << 33;
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("key tiles[1].crc32 must be an integer"));
  j = to_json(sample_manifest());
  j["levels"][0]["tolerance"] = "8m";
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("key levels[0].tolerance has the wrong type"));
  EXPECT_THAT(error_of([&] { manifest_from_json(nlohmann::json::array(), "m.json"); }),
              HasSubstr("not a JSON object"));
}

TEST(Manifest, NewerFormatIsRefused) {
  nlohmann::json j = to_json(sample_manifest());
  j["format_version"] = kManifestFormatVersion + 1;
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("manifest format version 2, this tnm reads 1"));
}

TEST_F(ManifestFiles, WriteReadRoundTripPrettySortedStable) {
  const Manifest m = sample_manifest();
  write_manifest(dir_, m);
  expect_same(read_manifest(dir_), m);
  const std::string text = read_file(dir_ / "manifest.json");
  write_manifest(dir_, m);
  EXPECT_EQ(read_file(dir_ / "manifest.json"), text);  // same manifest, same bytes
  EXPECT_THAT(text, HasSubstr("\n  \"config_hash\": \"0123456789abcdef\",\n"));
  EXPECT_EQ(text.back(), '\n');
  // Top-level keys in sorted order.
  std::vector<std::size_t> at;
  for (const char* k :
       {"\"config_hash\"", "\"crs_name\"", "\"crs_wkt\"", "\"format_version\"", "\"job_name\"", "\"levels\"",
        "\"networks\"", "\"summary\"", "\"tiles\"", "\"tnm_version\""})
    at.push_back(text.find(std::string("\n  ") + k));
  for (std::size_t i = 0; i < at.size(); ++i) ASSERT_NE(at[i], std::string::npos) << i;
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end()));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "manifest.json");
}

TEST(Manifest, TiledRoundTripIsExact) {
  const Manifest m = tiled_manifest();
  ASSERT_EQ(m.borders.size(), 17u);
  expect_same(manifest_from_json(to_json(m), "m"), m);
  expect_same(manifest_from_json(nlohmann::json::parse(to_json(m).dump(2)), "m"), m);
  const nlohmann::json j = to_json(m);
  EXPECT_EQ(j.at("tiling").at("cols"), 3);
  EXPECT_EQ(j.at("tiling").at("x_end"), 614000.5);
  EXPECT_EQ(j.at("borders").at(4).at("name"), "V_0_1");
  EXPECT_EQ(j.at("borders").at(4).at("file"), "borders/V_0_1.tnb");
  EXPECT_EQ(j.at("borders").at(4).at("crc32"), 0xFFFF000Au);
}

TEST(Manifest, SingleTileManifestsAreUnchangedAndOldOnesRead) {
  // Without a tiling and borders the JSON has exactly the keys it had before tiling.
  const nlohmann::json j = to_json(sample_manifest());
  EXPECT_FALSE(j.contains("tiling"));
  EXPECT_FALSE(j.contains("borders"));
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_THAT(keys, ::testing::ElementsAre("config_hash", "crs_name", "crs_wkt", "format_version", "job_name",
                                           "levels", "networks", "summary", "tiles", "tnm_version"));
  // An old manifest reads with the defaults: no tiling, no borders.
  const Manifest back = manifest_from_json(j, "old/manifest.json");
  EXPECT_FALSE(back.tiling.has_value());
  EXPECT_TRUE(back.borders.empty());
  expect_same(back, sample_manifest());
}

TEST(Manifest, TilingAndBorderKeysAreCheckedByName) {
  nlohmann::json j = to_json(tiled_manifest());
  j["tiling"].erase("size_y");
  j["tiling"].erase("rows");
  j["borders"][2].erase("crc32");
  j.erase("job_name");
  const std::string msg = error_of([&] { manifest_from_json(j, "m.json"); });
  EXPECT_THAT(msg, HasSubstr("m.json: manifest is missing keys job_name, tiling.size_y, tiling.rows, "
                             "borders[2].crc32"));
  j = to_json(tiled_manifest());
  j["tiling"]["cols"] = 2.5;
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("m.json: key tiling.cols must be an integer"));
  j = to_json(tiled_manifest());
  j["tiling"] = "3x2";
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("m.json: key tiling has the wrong type (object expected, found string)"));
  j = to_json(tiled_manifest());
  j["borders"] = {{"V_0_0"}};
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("m.json: manifest is missing keys"));
  j = to_json(tiled_manifest());
  j["borders"][0]["file"] = 12;
  EXPECT_THAT(error_of([&] { manifest_from_json(j, "m.json"); }),
              HasSubstr("key borders[0].file has the wrong type"));
}

TEST(Manifest, InconsistentTilingIsRefused) {
  const auto refused = [](auto&& edit) {
    Manifest m = tiled_manifest();
    edit(m);
    return error_of([&] { manifest_from_json(to_json(m), "m.json"); });
  };
  EXPECT_THAT(refused([](Manifest& m) { m.tiling->rows = 0; }),
              HasSubstr("m.json: key tiling is not a valid grid (cols and rows must be >= 1, found 3 x 0)"));
  EXPECT_THAT(refused([](Manifest& m) { m.tiling->size_x = -5000; }),
              HasSubstr("tiling is not a valid grid (size_x and size_y must be > 0)"));
  // The domain edge on or before the last interior line (x0 + 2 * 5000).
  EXPECT_THAT(refused([](Manifest& m) { m.tiling->x_end = m.tiling->x0 + 10000; }),
              HasSubstr("x_end / y_end must lie beyond the last interior grid line"));
  EXPECT_THAT(refused([](Manifest& m) { m.tiles[5].col = 3; }),
              HasSubstr("m.json: tiles[5] (3, 1) lies outside the 3 x 2 tiling"));
  EXPECT_THAT(refused([](Manifest& m) { m.tiles[5] = m.tiles[0]; }),
              HasSubstr("m.json: tiles[5] (0, 0) is listed twice"));
  EXPECT_THAT(refused([](Manifest& m) { m.borders[16].name = "V_0_0"; }),
              HasSubstr("m.json: borders[16] V_0_0 is listed twice"));
  // A shard manifest lists a share of the tiles: fine.
  Manifest shard = tiled_manifest();
  shard.tiles.erase(shard.tiles.begin(), shard.tiles.begin() + 3);
  expect_same(manifest_from_json(to_json(shard), "shard"), shard);
}

TEST_F(ManifestFiles, TiledStoreAndShardFiles) {
  const Manifest m = tiled_manifest();
  write_manifest(dir_, m);
  expect_same(read_manifest(dir_), m);
  const fs::path shard = dir_ / "manifest.shard-2-of-4.json";
  write_manifest_file(shard, m);
  expect_same(read_manifest_file(shard), m);
  EXPECT_EQ(read_file(shard), read_file(dir_ / "manifest.json"));
  EXPECT_THAT(error_of([&] { read_manifest_file(dir_ / "manifest.shard-9-of-4.json"); }),
              HasSubstr("manifest.shard-9-of-4.json: cannot read"));
}

TEST_F(ManifestFiles, NotAStore) {
  EXPECT_EQ(error_of([&] { read_manifest(dir_); }), dir_.string() + ": not a tnm store (no manifest.json)");
  EXPECT_EQ(error_of([&] { read_manifest(dir_ / "nope"); }),
            (dir_ / "nope").string() + ": not a tnm store (no manifest.json)");
  write_file_atomic(dir_ / "manifest.json", "{\"format_version\": 1,");
  EXPECT_THAT(error_of([&] { read_manifest(dir_); }),
              HasSubstr((dir_ / "manifest.json").string() + ": not valid JSON"));
}

}  // namespace
}  // namespace tnm
