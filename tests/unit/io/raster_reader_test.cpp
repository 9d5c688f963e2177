#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <tuple>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "gdal_fixtures.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/domain_clipper.hpp"
#include "io/readers.hpp"

namespace tnm {
namespace {

using testing::HasSubstr;

const std::string& utm13() {
  static const std::string w = resolve_crs("EPSG:32613", "crs");
  return w;
}

template <class F>
void expect_input_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

TEST(RasterReader, RockiesPrismDemToUtm) {
  const TerrainInput in = test::terrain(test::shared("rockies_north_prism_dem.tif"));
  const TerrainInfo info = inspect_terrain(in, {});
  EXPECT_TRUE(info.is_raster);
  EXPECT_EQ(info.cols, 289);
  EXPECT_EQ(info.rows, 84);
  EXPECT_EQ(info.count, 289u * 84u);
  EXPECT_TRUE(is_geographic(info.crs_wkt));
  // Outer post centres: -111 .. -99, 41.541667 .. 45 (half a 1/24 degree cell inside).
  EXPECT_NEAR(info.extent.min_x, -111.0, 1e-9);
  EXPECT_NEAR(info.extent.max_x, -99.0, 1e-9);
  EXPECT_NEAR(info.extent.min_y, 41.5208333333 + 1.0 / 48, 1e-8);
  EXPECT_NEAR(info.extent.max_y, 45.0, 1e-9);
  EXPECT_NEAR(info.lonlat.min_x, -111.0, 1e-9);
  EXPECT_NEAR(info.lonlat.max_y, 45.0, 1e-9);

  Timer t;
  const TerrainSamples s = read_terrain(in, {}, utm13(), "skip");
  std::cout << "[ time ] rockies_north_prism_dem.tif -> EPSG:32613: " << t.seconds() << " s\n";
  ASSERT_EQ(s.points.size(), 289u * 84u);
  EXPECT_EQ(s.grid_cols, 289);
  EXPECT_EQ(s.grid_rows, 84);
  ASSERT_EQ(s.post_index.size(), s.points.size());
  for (std::size_t k = 0; k < s.post_index.size(); ++k) ASSERT_EQ(s.post_index[k], k);
  EXPECT_EQ(s.nodata_skipped, 0u);
  EXPECT_EQ(s.invalid_skipped, 0u);
  Box2 b;
  for (const Vec3& p : s.points) {
    b.expand(p.x, p.y);
    ASSERT_GT(p.z, 400.0);
    ASSERT_LT(p.z, 3800.0);
  }
  // Zone 13 (central meridian 105 W): 6 degrees either side at 41.5..45 N, i.e.
  // 473..500 km either side of the false easting of 500 km.
  EXPECT_GT(b.min_x, -2000.0);
  EXPECT_LT(b.min_x, 30000.0);
  EXPECT_GT(b.max_x, 970000.0);
  EXPECT_LT(b.max_x, 1002000.0);
  EXPECT_GT(b.min_y, 4.5e6);
  EXPECT_LT(b.max_y, 5.1e6);
  // Row 0 is north: the first post is the north-west corner.
  EXPECT_GT(s.points[0].y, s.points[288 * 0 + 289 * 83].y);
  EXPECT_LT(s.points[0].x, s.points[288].x);

  // Domain: CCW, one vertex per edge post, every post inside or on it.
  EXPECT_EQ(s.domain.size(), 2u * (288 + 83));
  EXPECT_GT(io_detail::signed_area2(s.domain), 0.0);
  const io_detail::DomainClipper clip(s.domain);
  for (const Vec3& p : s.points) ASSERT_TRUE(clip.contains(p.xy())) << p.x << " " << p.y;
  // Corner posts are domain vertices, bit for bit.
  for (const std::size_t k :
       {std::size_t{0}, std::size_t{288}, std::size_t{289 * 83}, std::size_t{289 * 84 - 1}}) {
    EXPECT_NE(std::find(s.domain.begin(), s.domain.end(), s.points[k].xy()), s.domain.end());
  }
}

TEST(RasterReader, RockiesInItsOwnCrsIsIdentity) {
  const TerrainInput in = test::terrain(test::shared("rockies_north_prism_dem.tif"));
  const TerrainSamples s = read_terrain(in, {}, resolve_crs("EPSG:4326", "crs"), "skip");
  EXPECT_NEAR(s.points[0].x, -111.0, 1e-12);
  EXPECT_NEAR(s.points[0].y, 45.0, 1e-12);
  EXPECT_NEAR(s.points[1].x - s.points[0].x, 1.0 / 24, 1e-12);
}

TEST(RasterReader, JacksboroDem) {
  const TerrainInput in = test::terrain(test::shared("jacksboro_dem.tif"));
  Timer t;
  const TerrainSamples s = read_terrain(in, {}, resolve_crs("EPSG:32616", "crs"), "skip");
  std::cout << "[ time ] jacksboro_dem.tif -> EPSG:32616: " << t.seconds() << " s\n";
  EXPECT_EQ(s.points.size(), 403u * 344u);
  EXPECT_GT(io_detail::signed_area2(s.domain), 0.0);
}

TEST(RasterReader, VolcanoLocalCrsReadsWithIdentity) {
  const TerrainInput in = test::terrain(test::shared("volcano_dem.tif"));
  const TerrainInfo info = inspect_terrain(in, {});
  EXPECT_TRUE(is_local(info.crs_wkt));
  EXPECT_TRUE(info.lonlat.empty());
  EXPECT_EQ(info.cols, 61);
  EXPECT_EQ(info.rows, 87);
  Timer t;
  const TerrainSamples s = read_terrain(in, {}, info.crs_wkt, "skip");
  std::cout << "[ time ] volcano_dem.tif (local CRS): " << t.seconds() << " s\n";
  ASSERT_EQ(s.points.size(), 61u * 87u);
  // Posts at cell centres of the 10 m grid, x 0..610, y 0..870, row 0 north.
  EXPECT_EQ(s.points[0].x, 5.0);
  EXPECT_EQ(s.points[0].y, 865.0);
  EXPECT_EQ(s.points.back().x, 605.0);
  EXPECT_EQ(s.points.back().y, 5.0);
  Box2 z;
  for (const Vec3& p : s.points) z.expand(p.z, p.z);
  EXPECT_EQ(z.min_x, 94.0);
  EXPECT_EQ(z.max_x, 195.0);
  EXPECT_EQ(s.domain.size(), 2u * (60 + 86));
  EXPECT_DOUBLE_EQ(io_detail::signed_area2(s.domain), 2.0 * 600 * 860);

  expect_input_error([&] { read_terrain(in, {}, utm13(), "skip"); },
                     {"volcano_dem.tif", "local engineering CRS"});
}

TEST(RasterReader, RotatedGeotransformPutsPostsAtCellCentres) {
  test::TempDir dir;
  const double gt[6] = {1000, 10, 2, 5000, 1, -10};
  test::write_geotiff(dir.file("rot.tif"), 3, 2, {1, 2, 3, 4, 5, 6}, gt, test::epsg_wkt(32613));
  const TerrainSamples s = read_terrain(test::terrain(dir.file("rot.tif")), {}, utm13(), "fail");
  ASSERT_EQ(s.points.size(), 6u);
  // post (c, r) = gt0 + (c+.5) gt1 + (r+.5) gt2, gt3 + (c+.5) gt4 + (r+.5) gt5
  EXPECT_EQ(s.points[5].x, 1000 + 2.5 * 10 + 1.5 * 2);
  EXPECT_EQ(s.points[5].y, 5000 + 2.5 * 1 - 1.5 * 10);
  EXPECT_EQ(s.points[5].z, 6.0);
  EXPECT_GT(io_detail::signed_area2(s.domain), 0.0);
  EXPECT_EQ(s.domain.size(), 6u);
}

TEST(RasterReader, NodataIsSkippedAndCounted) {
  test::TempDir dir;
  const double gt[6] = {0, 1, 0, 3, 0, -1};
  test::write_geotiff(dir.file("nd.tif"), 3, 3, {1, -9999, 3, 4, 5, -9999, 7, 8, 9}, gt,
                      test::epsg_wkt(32613), -9999.0);
  const TerrainSamples s = read_terrain(test::terrain(dir.file("nd.tif")), {}, utm13(), "fail");
  EXPECT_EQ(s.points.size(), 7u);
  EXPECT_EQ(s.nodata_skipped, 2u);
  EXPECT_EQ(s.post_index[1], kNone);
  EXPECT_EQ(s.post_index[5], kNone);
  EXPECT_EQ(s.points[s.post_index[8]].z, 9.0);
  // TerrainInput::nodata overrides the band's value.
  const TerrainSamples o = read_terrain(
      test::terrain(dir.file("nd.tif"), "", [](TerrainInput& t) { t.nodata = 5.0; }), {}, utm13(), "fail");
  EXPECT_EQ(o.nodata_skipped, 1u);
  EXPECT_EQ(o.points.size(), 8u);  // -9999 now counts as a height
  EXPECT_EQ(o.points[1].z, -9999.0);
}

// A band's scale, offset and unit make its values heights in metres, in every read
// (the whole raster, a window, a window reader); nodata is the stored value; the plan
// is told what was applied.
TEST(RasterReader, BandScaleOffsetAndFeetBecomeMetres) {
  test::TempDir dir;
  const double gt[6] = {500000, 10, 0, 5000030, 0, -10};
  const std::vector<double> stored{100, -9999, 300, 400, 500, 600, 700, 800, 900};
  const auto make = [&](const std::string& name, double scale, double offset, const char* unit) {
    test::write_geotiff(dir.file(name), 3, 3, stored, gt, test::epsg_wkt(32613), -9999.0);
    GDALDatasetUniquePtr ds(GDALDataset::Open(dir.file(name).c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE));
    GDALRasterBand* b = ds->GetRasterBand(1);
    b->SetScale(scale);
    b->SetOffset(offset);
    b->SetUnitType(unit);
  };
  make("dm.tif", 0.1, 50, "m");
  make("ft.tif", 1, 0, "ft");
  make("usft.tif", 0.5, 0, "US survey foot");
  make("odd.tif", 1, 0, "DN");
  make("plain.tif", 1, 0, "metre");
  // No band unit, a compound CRS whose heights are NAVD88 (ftUS) (EPSG:6360).
  make("cmp.tif", 1, 0, "");
  {
    std::ofstream vrt(dir.file("cmp.vrt"));
    vrt << "<VRTDataset rasterXSize=\"3\" rasterYSize=\"3\"><SRS>EPSG:32613+6360</SRS>"
           "<GeoTransform>500000, 10, 0, 5000030, 0, -10</GeoTransform>"
           "<VRTRasterBand dataType=\"Float64\" band=\"1\"><NoDataValue>-9999</NoDataValue>"
           "<SimpleSource><SourceFilename relativeToVRT=\"1\">cmp.tif</SourceFilename>"
           "<SourceBand>1</SourceBand></SimpleSource></VRTRasterBand></VRTDataset>";
  }
  const Box2 all{499990, 4999990, 500040, 5000040};
  for (const auto& [name, factor, note] :
       {std::tuple{"dm.tif", 0.0, "scale 0.1 and offset 50 applied"},
        std::tuple{"ft.tif", 0.3048, "converted from 'ft' to metres (x 0.3048)"},
        std::tuple{"usft.tif", 0.5 * 1200.0 / 3937, "converted from 'US survey foot' to metres"},
        std::tuple{"odd.tif", 1.0, "the band's unit 'DN' is not a length unit tnm knows"},
        std::tuple{"plain.tif", 1.0, ""},
        std::tuple{"cmp.vrt", 1200.0 / 3937, "converted from the vertical CRS's unit 'US survey foot'"}}) {
    SCOPED_TRACE(name);
    const TerrainInput in = test::terrain(dir.file(name));
    const TerrainInfo info = inspect_terrain(in, {});
    if (std::string(note).empty())
      EXPECT_EQ(info.height_note, "");
    else
      EXPECT_THAT(info.height_note, HasSubstr(note));
    const auto expected = [&](double v) { return factor == 0 ? v * 0.1 + 50 : v * factor; };
    const TerrainSamples whole = read_terrain(in, {}, utm13(), "fail");
    const TerrainSamples window = read_terrain_window(in, {}, utm13(), all, "fail");
    TerrainWindowReader reader(in, {}, utm13(), "fail");
    const TerrainSamples again = reader.read(all);
    for (const TerrainSamples* s : {&whole, &window, &again}) {
      ASSERT_EQ(s->points.size(), 8u);  // -9999 is nodata as stored, whatever the scale
      EXPECT_EQ(s->nodata_skipped, 1u);
      std::vector<double> z;
      for (const Vec3& p : s->points) z.push_back(p.z);
      std::vector<double> want;
      for (const double v : stored)
        if (v != -9999) want.push_back(expected(v));
      std::sort(z.begin(), z.end());
      ASSERT_EQ(z.size(), want.size());
      for (std::size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(z[i], want[i], 1e-12 * std::abs(want[i]));
    }
  }
}

TEST(RasterReader, NaNSkippedOrFatal) {
  test::TempDir dir;
  const double gt[6] = {0, 1, 0, 2, 0, -1};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  test::write_geotiff(dir.file("nan.tif"), 2, 2, {1, nan, 3, std::numeric_limits<double>::infinity()}, gt,
                      test::epsg_wkt(32613));
  const TerrainSamples s = read_terrain(test::terrain(dir.file("nan.tif")), {}, utm13(), "skip");
  EXPECT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.invalid_skipped, 2u);
  expect_input_error([&] { read_terrain(test::terrain(dir.file("nan.tif")), {}, utm13(), "fail"); },
                     {"nan.tif", "column 1, row 0"});
}

TEST(RasterReader, AllNodataIsAnError) {
  test::TempDir dir;
  const double gt[6] = {0, 1, 0, 2, 0, -1};
  test::write_geotiff(dir.file("empty.tif"), 2, 2, {-1, -1, -1, -1}, gt, test::epsg_wkt(32613), -1.0);
  expect_input_error([&] { read_terrain(test::terrain(dir.file("empty.tif")), {}, utm13(), "skip"); },
                     {"empty.tif: no valid sample (all nodata)"});
}

TEST(RasterReader, NoCrsIsAnErrorUnlessSet) {
  test::TempDir dir;
  const double gt[6] = {500000, 10, 0, 4500000, 0, -10};
  test::write_geotiff(dir.file("nocrs.tif"), 2, 2, {1, 2, 3, 4}, gt, "");
  const TerrainInput in = test::terrain(dir.file("nocrs.tif"));
  expect_input_error([&] { inspect_terrain(in, {}); }, {"nocrs.tif: raster has no CRS", "terrain[i].crs"});
  expect_input_error([&] { read_terrain(in, {}, utm13(), "skip"); }, {"nocrs.tif: raster has no CRS"});
  TerrainInput with = in;
  with.crs = "EPSG:32613";
  const TerrainInfo info = inspect_terrain(with, {});
  EXPECT_TRUE(same_crs(info.crs_wkt, utm13()));
  EXPECT_NEAR(info.lonlat.min_x, -105.0, 0.01);
  EXPECT_EQ(read_terrain(with, {}, utm13(), "skip").points.size(), 4u);
}

TEST(RasterReader, MissingOrUnreadableFile) {
  test::TempDir dir;
  expect_input_error([&] { inspect_terrain(test::terrain(dir.file("nope.tif")), {}); },
                     {"nope.tif: file not found"});
  expect_input_error([&] { read_terrain(test::terrain("nope.tif"), dir.path(), utm13(), "skip"); },
                     {dir.file("nope.tif"), "file not found"});
  std::ofstream(dir.file("junk.tif")) << "this is not a raster\n\x01\x02";
  expect_input_error([&] { inspect_terrain(test::terrain(dir.file("junk.tif")), {}); },
                     {"junk.tif", "GDAL cannot read"});
  expect_input_error(
      [&] {
        inspect_terrain(test::terrain(dir.file("junk.tif"), "", [](TerrainInput& t) { t.kind = "raster"; }),
                        {});
      },
      {"junk.tif: GDAL cannot read it as a raster"});
  expect_input_error(
      [&] {
        read_terrain(test::terrain(test::shared("volcano_dem.tif"), "", [](TerrainInput& t) { t.band = 2; }),
                     {}, utm13(), "skip");
      },
      {"band 2 not found"});
}

TEST(RasterReader, RelativePathsResolveAgainstBaseDir) {
  const TerrainInfo info = inspect_terrain(test::terrain("volcano_dem.tif"), TNM_SHARED_DATA);
  EXPECT_EQ(info.cols, 61);
  EXPECT_THAT(info.path, HasSubstr("volcano_dem.tif"));
}

}  // namespace
}  // namespace tnm
