#include "pipeline/input_report.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "store/tile_file.hpp"

namespace tnm {
namespace {

TEST(InputReport, GroupsSamplesByInputAndReasonKeepingTheFirst) {
  InputReport r;
  r.skip_sample("a.tif", "invalid height", Vec2{1, 2}, TileKey{0, 0});
  r.skip_sample("a.tif", "invalid height", Vec2{3, 4}, TileKey{0, 0});
  r.skip_sample("b.csv", "invalid height", Vec2{5, 6}, TileKey{0, 0});
  r.skip_sample("a.tif", "outlier", std::nullopt, TileKey{0, 0}, 7);
  ASSERT_EQ(r.samples_skipped.size(), 3u);
  EXPECT_EQ(r.samples_skipped[0].count, 2u);
  EXPECT_EQ(*r.samples_skipped[0].first, (Vec2{1, 2}));
  EXPECT_EQ(r.samples_skipped[2].count, 7u);
  EXPECT_FALSE(r.samples_skipped[2].first.has_value());
  EXPECT_EQ(r.skipped_count(), 10u);
}

// Tiles finish in any order and shards merge in any order: the first sample of a group
// is always the one of the earliest tile in canonical (row-major) order.
TEST(InputReport, MergeKeepsTheFirstOfTheEarliestTileInAnyOrder) {
  InputReport t10, t01, t00;
  t10.samples_read = 5;
  t10.skip_sample("a", "r", Vec2{10, 0}, TileKey{1, 0});
  t01.samples_read = 6;
  t01.skip_sample("a", "r", Vec2{0, 10}, TileKey{0, 1});
  t01.skip_sample("a", "s", Vec2{0, 11}, TileKey{0, 1});
  t00.samples_read = 7;
  t00.skip_sample("a", "s", Vec2{0, 1}, TileKey{0, 0});
  const InputReport* orders[][3] = {{&t10, &t01, &t00}, {&t00, &t01, &t10}, {&t01, &t00, &t10}};
  std::string first_json;
  for (const auto& order : orders) {
    InputReport all;
    for (const InputReport* p : order) all.merge_samples(*p);
    EXPECT_EQ(all.samples_read, 18u);
    ASSERT_EQ(all.samples_skipped.size(), 2u);
    EXPECT_EQ(all.samples_skipped[0].reason, "s");  // first sample in tile 0_0
    EXPECT_EQ(*all.samples_skipped[0].first, (Vec2{0, 1}));
    EXPECT_EQ(all.samples_skipped[1].reason, "r");  // first in tile 1_0 (row 0)
    EXPECT_EQ(*all.samples_skipped[1].first, (Vec2{10, 0}));
    EXPECT_EQ(all.samples_skipped[1].count, 2u);
    const std::string j = to_json(all).dump();
    if (first_json.empty()) first_json = j;
    EXPECT_EQ(j, first_json);
  }
}

TEST(InputReport, JsonSchemaAndRoundTrip) {
  InputReport r;
  r.samples_read = 100;
  r.skip_sample("dem.tif", "invalid height (NaN, infinite or null)", Vec2{500005.5, 4.25}, TileKey{2, 1}, 3);
  r.features.push_back({"rivers", "rivers", 7, "zero-length link", Vec2{1, 2}});
  r.features.push_back({"roads", "roads", 9, "no geometry (null)", std::nullopt});
  const nlohmann::json j = to_json(r);
  EXPECT_EQ(j["samples"]["read"], 100);
  const auto& g = j["samples"]["skipped"][0];
  EXPECT_EQ(g["reason"], "invalid height (NaN, infinite or null)");
  EXPECT_EQ(g["count"], 3);
  EXPECT_EQ(g["first"]["x"], 500005.5);
  EXPECT_EQ(g["first"]["y"], 4.25);
  EXPECT_EQ(g["first"]["tile"], "2_1");
  EXPECT_EQ(j["features"][0]["network"], "rivers");
  EXPECT_EQ(j["features"][0]["layer"], "rivers");
  EXPECT_EQ(j["features"][0]["feature"], 7);
  EXPECT_EQ(j["features"][0]["x"], 1.0);
  EXPECT_TRUE(j["features"][1]["x"].is_null());
  const InputReport back = input_report_from_json(j);
  EXPECT_EQ(to_json(back), j);
}

TEST(InputReport, WrittenIntoTheStore) {
  const auto dir = std::filesystem::temp_directory_path() / "tnm_input_report_test";
  std::filesystem::remove_all(dir);
  InputReport r;
  r.samples_read = 1;
  write_input_report(dir, r);
  const auto j = nlohmann::json::parse(read_file(dir / "qa" / "input.json"));
  EXPECT_EQ(j["samples"]["read"], 1);
  EXPECT_TRUE(j["samples"]["skipped"].empty());
  EXPECT_TRUE(j["features"].empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tnm
