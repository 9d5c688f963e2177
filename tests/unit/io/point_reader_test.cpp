#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogr_core.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iostream>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "gdal_fixtures.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "model/predicates.hpp"

namespace tnm {
namespace {

using testing::HasSubstr;

template <class F>
void expect_input_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

const std::string& lidar_crs() {
  static const std::string w =
      inspect_terrain(test::terrain(test::shared("cgal_b9_lidar.gpkg"), "points"), {}).crs_wkt;
  return w;
}

void expect_hull_contains_all(const TerrainSamples& s) {
  ASSERT_GE(s.domain.size(), 3u);
  EXPECT_GT(io_detail::signed_area2(s.domain), 0.0);
  for (const Vec3& p : s.points)
    for (std::size_t i = 0; i < s.domain.size(); ++i)
      ASSERT_GE(orient2d(s.domain[i], s.domain[(i + 1) % s.domain.size()], p.xy()), 0);
}

TEST(PointReader, LidarGeoPackage) {
  const TerrainInput in = test::terrain(test::shared("cgal_b9_lidar.gpkg"), "points");
  const TerrainInfo info = inspect_terrain(in, {});
  EXPECT_FALSE(info.is_raster);
  EXPECT_EQ(info.count, 22300u);
  EXPECT_TRUE(is_local(info.crs_wkt));
  EXPECT_TRUE(info.lonlat.empty());
  EXPECT_NEAR(info.extent.min_x, 596648.0625, 1e-6);
  EXPECT_NEAR(info.extent.max_y, 243731.984375, 1e-6);

  Timer t;
  const TerrainSamples s = read_terrain(in, {}, info.crs_wkt, "skip");
  std::cout << "[ time ] cgal_b9_lidar.gpkg:points (22,300 PointZ): " << t.seconds() << " s\n";
  EXPECT_EQ(s.points.size(), 22299u);
  EXPECT_EQ(s.duplicates_skipped, 1u);
  EXPECT_EQ(s.grid_cols, 0);
  EXPECT_TRUE(s.post_index.empty());
  // The duplicated x,y keeps the first z in file order (README: 83.35 and 75.78).
  int found = 0;
  for (const Vec3& p : s.points)
    if (p.x == 596663.0 && p.y == 243703.90625) {
      ++found;
      EXPECT_NEAR(p.z, 83.35, 0.01);
    }
  EXPECT_EQ(found, 1);
  expect_hull_contains_all(s);
}

TEST(PointReader, LidarCsvMatchesGeoPackage) {
  TerrainInput in = test::terrain(test::shared("cgal_b9_lidar.csv"));
  expect_input_error([&] { inspect_terrain(in, {}); }, {"cgal_b9_lidar.csv", "has no CRS"});
  in.crs = lidar_crs();
  const TerrainInfo info = inspect_terrain(in, {});
  EXPECT_EQ(info.count, 22300u);
  Timer t;
  const TerrainSamples csv = read_terrain(in, {}, lidar_crs(), "skip");
  std::cout << "[ time ] cgal_b9_lidar.csv (22,300 rows): " << t.seconds() << " s\n";
  const TerrainSamples gpkg =
      read_terrain(test::terrain(test::shared("cgal_b9_lidar.gpkg"), "points"), {}, lidar_crs(), "skip");
  ASSERT_EQ(csv.points.size(), 22299u);
  EXPECT_EQ(csv.duplicates_skipped, 1u);
  ASSERT_EQ(csv.points.size(), gpkg.points.size());
  // File order is kept; the CSV prints 6 decimals.
  EXPECT_EQ(csv.points[0].x, 596732.4375);
  EXPECT_EQ(csv.points[0].y, 243629.125);
  for (std::size_t i = 0; i < csv.points.size(); ++i) {
    ASSERT_NEAR(csv.points[i].x, gpkg.points[i].x, 1e-6) << i;
    ASSERT_NEAR(csv.points[i].y, gpkg.points[i].y, 1e-6) << i;
    ASSERT_NEAR(csv.points[i].z, gpkg.points[i].z, 1e-6) << i;
  }
  expect_hull_contains_all(csv);
}

TEST(PointReader, GroundLayerAndMissingLayer) {
  const TerrainSamples g =
      read_terrain(test::terrain(test::shared("cgal_b9_lidar.gpkg"), "ground"), {}, lidar_crs(), "skip");
  EXPECT_EQ(g.points.size() + g.duplicates_skipped, 1567u);
  expect_input_error(
      [&] {
        read_terrain(test::terrain(test::shared("cgal_b9_lidar.gpkg"), "roofs"), {}, lidar_crs(), "skip");
      },
      {"cgal_b9_lidar.gpkg: layer 'roofs' not found (layers: ", "points", "ground"});
}

TEST(PointReader, CsvWithZField_NaN_AndReprojection) {
  test::TempDir dir;
  {
    std::ofstream f(dir.file("pts.csv"));
    f << "x,y,elev\n-105.0,45.0,100\n-104.9,45.0,101\n-105.0,45.1,nan\n-104.9,45.1,103\n-105.0,45.0,99\n";
  }
  TerrainInput in = test::terrain(dir.file("pts.csv"), "", [](TerrainInput& t) {
    t.z_field = "elev";
    t.crs = "EPSG:4326";
  });
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  const TerrainSamples s = read_terrain(in, {}, utm, "skip");
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_EQ(s.invalid_skipped, 1u);
  EXPECT_EQ(s.duplicates_skipped, 1u);
  EXPECT_NEAR(s.points[0].x, 500000.0, 1e-6);
  EXPECT_EQ(s.points[0].z, 100.0);
  EXPECT_EQ(s.points[2].z, 103.0);
  EXPECT_EQ(s.domain.size(), 3u);
  expect_input_error([&] { read_terrain(in, {}, utm, "fail"); }, {"pts.csv", "fid 3", "invalid height"});
  in.z_field = "height";
  expect_input_error([&] { read_terrain(in, {}, utm, "skip"); }, {"z_field 'height' not found", "elev"});
}

// A point at the x,y of an earlier one with another height is a bad sample: fatal with
// fail (naming both fids), dropped with skip (the first is kept) and, in a window read,
// listed with its position. An exact duplicate is dropped silently. A text height that
// is empty or not a number is a bad sample too (GDAL would read it as 0).
TEST(PointReader, ConflictingDuplicatesAndTextHeightsFollowOnBadSample) {
  test::TempDir dir;
  std::ofstream(dir.file("dup.csv")) << "x,y,z\n0,0,1\n10,0,2\n0,10,3\n10,0,2\n0,10,4\n";
  std::ofstream(dir.file("text.csv")) << "x,y,z\n0,0,1\n10,0,2\n0,10,3\n10,10,\n5,5,abc\n";
  const auto input = [&](const char* name) {
    return test::terrain(dir.file(name), "", [](TerrainInput& t) {
      t.z_field = "z";
      t.crs = "EPSG:32613";
    });
  };
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  const TerrainSamples d = read_terrain(input("dup.csv"), {}, utm, "skip");
  EXPECT_EQ(d.points.size(), 3u);
  EXPECT_EQ(d.duplicates_skipped, 2u);
  EXPECT_EQ(d.invalid_skipped, 0u);
  EXPECT_EQ(d.points[2], (Vec3{0, 10, 3}));  // the first in file order
  expect_input_error([&] { read_terrain(input("dup.csv"), {}, utm, "fail"); },
                     {"dup.csv:dup fid 5: duplicate x,y (0, 10) of fid 3 with another height (4 and 3)",
                      "on_bad_sample: fail"});
  const Box2 all{-1, -1, 11, 11};
  const TerrainSamples w = read_terrain_window(input("dup.csv"), {}, utm, all, "skip");
  ASSERT_EQ(w.skipped.size(), 1u);  // the exact duplicate is no fault
  EXPECT_EQ(w.skipped[0].at, (Vec2{0, 10}));
  EXPECT_EQ(w.skipped[0].fault, SkippedSample::Fault::duplicate_conflict);
  expect_input_error([&] { read_terrain_window(input("dup.csv"), {}, utm, all, "fail"); }, {"fid 5: duplicate x,y"});

  const TerrainSamples t = read_terrain(input("text.csv"), {}, utm, "skip");
  EXPECT_EQ(t.points.size(), 3u);
  EXPECT_EQ(t.invalid_skipped, 2u);
  expect_input_error([&] { read_terrain(input("text.csv"), {}, utm, "fail"); },
                     {"text.csv:text fid 4: z_field 'z' is null (empty)"});
  const TerrainSamples tw = read_terrain_window(input("text.csv"), {}, utm, all, "skip");
  ASSERT_EQ(tw.skipped.size(), 2u);
  EXPECT_EQ(tw.skipped[0].at, (Vec2{10, 10}));
  EXPECT_EQ(tw.skipped[1].at, (Vec2{5, 5}));
  EXPECT_EQ(tw.skipped[1].fault, SkippedSample::Fault::invalid_height);
  std::ofstream(dir.file("text2.csv")) << "x,y,z\n0,0,1\n10,0,2\n0,10,3\n5,5,abc\n";
  expect_input_error([&] { read_terrain(input("text2.csv"), {}, utm, "fail"); },
                     {"text2.csv:text2 fid 4: z_field 'z' is not a number ('abc')"});
}

TEST(PointReader, PointsWithoutZNeedAZField) {
  test::TempDir dir;
  test::write_layer(dir.file("flat.gpkg"), "pts", test::epsg_wkt(32613), wkbPoint, {},
                    {{"POINT (0 0)", {}}, {"POINT (1 0)", {}}, {"POINT (0 1)", {}}});
  expect_input_error(
      [&] { read_terrain(test::terrain(dir.file("flat.gpkg")), {}, resolve_crs("EPSG:32613", "c"), "skip"); },
      {"flat.gpkg:pts fid 1", "no Z"});
}

// Delimited text as LiDAR and survey exports come: a .txt with a header, a tab-separated
// .tsv, and an ASCII .xyz without a header (columns x y z, space-separated) read as the
// same points as the .csv.
TEST(PointReader, TextPointsInOtherSeparatorsAndWithoutAHeader) {
  test::TempDir dir;
  const std::vector<std::array<const char*, 3>> rows = {{"500000.5", "4500000.25", "12.5"},
                                                        {"500010", "4500000", "13"},
                                                        {"500003.125", "4500008", "11.75"},
                                                        {"500011", "4500012.5", "14"},
                                                        {"500006", "4500005", "12"}};
  const auto write = [&](const char* name, const char* header, char sep) {
    std::ofstream f(dir.file(name));
    if (header) f << header << "\n";
    for (const auto& r : rows) f << r[0] << sep << r[1] << sep << r[2] << "\n";
  };
  write("ref.csv", "x,y,z", ',');
  write("pts.txt", "x,y,z", ',');
  write("tab.tsv", "x\ty\tz", '\t');
  write("ascii.xyz", nullptr, ' ');
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  const auto input = [&](const char* name) {
    return test::terrain(dir.file(name), "", [](TerrainInput& t) { t.crs = "EPSG:32613"; });
  };
  const TerrainSamples ref = read_terrain(input("ref.csv"), {}, utm, "fail");
  ASSERT_EQ(ref.points.size(), rows.size());
  EXPECT_EQ(ref.points[0], (Vec3{500000.5, 4500000.25, 12.5}));
  for (const char* name : {"pts.txt", "tab.tsv", "ascii.xyz"}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(inspect_terrain(input(name), {}).count, rows.size());
    const TerrainSamples s = read_terrain(input(name), {}, utm, "fail");
    EXPECT_EQ(s.points, ref.points);
    EXPECT_EQ(s.domain, ref.domain);
  }
  // A height that is not a number is a bad sample (skipped, or an error naming the
  // file as given, without the driver's "CSV:" prefix, the row and the text).
  std::ofstream(dir.file("bad.xyz")) << "0 0 1\n10 0 2\n0 10 x\n10 10 4\n5 5 5\n";
  expect_input_error(
      [&] { read_terrain(input("bad.xyz"), {}, utm, "fail"); },
      {dir.file("bad.xyz") + ":bad fid 3: z_field 'field_3' is not a number ('x') (on_bad_sample: fail)"});
  const TerrainSamples skipped = read_terrain(input("bad.xyz"), {}, utm, "skip");
  EXPECT_EQ(skipped.points.size(), 4u);
  EXPECT_EQ(skipped.invalid_skipped, 1u);
  std::ofstream(dir.file("bad.csv")) << "x,y,z\n0,0,1\n10,0,\n0,10,3\n10,10,4\n";
  expect_input_error([&] { read_terrain(input("bad.csv"), {}, utm, "fail"); },
                     {dir.file("bad.csv") + ":bad fid 2: z_field 'z' is null (empty) (on_bad_sample: fail)"});
  EXPECT_EQ(read_terrain(input("bad.csv"), {}, utm, "skip").points.size(), 3u);
}

TEST(PointReader, CollinearPointsSpanNoArea) {
  test::TempDir dir;
  test::write_layer(dir.file("line.gpkg"), "pts", test::epsg_wkt(32613), wkbPoint25D, {},
                    {{"POINT Z (0 0 1)", {}}, {"POINT Z (1 1 1)", {}}, {"POINT Z (2 2 1)", {}}});
  expect_input_error(
      [&] { read_terrain(test::terrain(dir.file("line.gpkg")), {}, resolve_crs("EPSG:32613", "c"), "skip"); },
      {"line.gpkg:pts", "span no area"});
}

}  // namespace
}  // namespace tnm
