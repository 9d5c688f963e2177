// Tiled-job readers: raster_lattice, terrain_extent, terrain_outline and
// read_terrain_window, checked against read_terrain (the reference) sample for sample.
#include <fmt/format.h>
#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <thread>
#include <tuple>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "gdal_fixtures.hpp"
#include "io/crs.hpp"
#include "io/input_shape.hpp"
#include "io/readers.hpp"
#include "io/terrain_readers.hpp"
#include "support/synthetic.hpp"

namespace tnm {
namespace {

using testing::HasSubstr;

const std::string& crs_of(const std::string& epsg) {
  static std::map<std::string, std::string> cache;
  auto& w = cache[epsg];
  if (w.empty()) w = resolve_crs(epsg, "crs");
  return w;
}

const std::string& lidar_crs() {
  static const std::string w =
      inspect_terrain(test::terrain(test::shared("cgal_b9_lidar.gpkg"), "points"), {}).crs_wkt;
  return w;
}

TerrainInput lidar_csv() {
  TerrainInput in = test::terrain(test::shared("cgal_b9_lidar.csv"));
  in.crs = lidar_crs();
  return in;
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

Box2 bbox(const std::vector<Vec3>& pts) {
  Box2 b;
  for (const Vec3& p : pts) b.expand(p.x, p.y);
  return b;
}

std::vector<Vec3> filtered(const std::vector<Vec3>& pts, const Box2& w) {
  std::vector<Vec3> out;
  for (const Vec3& p : pts)
    if (w.contains(p.x, p.y)) out.push_back(p);
  return out;
}

// The window read must be read_terrain filtered to the closed window: same points,
// same order, same bits; the raster sub-grid must index them like read_terrain does.
void expect_window_matches(const TerrainSamples& full, const TerrainSamples& win, const Box2& w,
                           const std::string& label) {
  SCOPED_TRACE(label);
  const std::vector<Vec3> expected = filtered(full.points, w);
  ASSERT_EQ(win.points.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(win.points[i], expected[i]) << "sample " << i;
  }
  EXPECT_EQ(win.domain, full.domain);
  if (full.grid_cols == 0) {
    EXPECT_EQ(win.grid_cols, 0);
    return;
  }
  ASSERT_EQ(win.post_index.size(), std::size_t(win.grid_cols) * win.grid_rows);
  std::size_t indexed = 0;
  for (int r = 0; r < win.grid_rows; ++r)
    for (int c = 0; c < win.grid_cols; ++c) {
      const std::uint32_t k = win.post_index[std::size_t(r) * win.grid_cols + c];
      const std::uint32_t f =
          full.post_index[std::size_t(win.grid_row0 + r) * full.grid_cols + (win.grid_col0 + c)];
      if (k == kNone) {
        // Outside the window or nodata.
        ASSERT_TRUE(f == kNone || !w.contains(full.points[f].x, full.points[f].y));
        continue;
      }
      ASSERT_NE(f, kNone);
      ASSERT_EQ(win.points[k], full.points[f]);
      ++indexed;
    }
  EXPECT_EQ(indexed, win.points.size());
}

using Key = std::tuple<double, double, double>;

// Splits the extent into n x n closed windows on the given lines and checks each
// window and the union (as a multiset keyed by exact coordinates).
void check_split(const TerrainInput& in, const std::string& working, const std::vector<double>& xs,
                 const std::vector<double>& ys, const TerrainSamples& full) {
  std::map<Key, int> in_windows;  // times each sample came back
  std::map<Key, int> expected;    // number of windows containing each sample
  for (std::size_t j = 0; j + 1 < ys.size(); ++j)
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
      const Box2 w{xs[i], ys[j], xs[i + 1], ys[j + 1]};
      const TerrainSamples s = read_terrain_window(in, {}, working, w, "skip");
      expect_window_matches(full, s, w, "window " + std::to_string(i) + "," + std::to_string(j));
      for (const Vec3& p : s.points) ++in_windows[{p.x, p.y, p.z}];
      for (const Vec3& p : full.points)
        if (w.contains(p.x, p.y)) ++expected[{p.x, p.y, p.z}];
    }
  std::map<Key, int> all;
  for (const Vec3& p : full.points) ++all[{p.x, p.y, p.z}];
  EXPECT_EQ(in_windows, expected);
  // Every sample of read_terrain is in some window, and nothing else is.
  ASSERT_EQ(in_windows.size(), all.size());
  for (auto it = in_windows.begin(), jt = all.begin(); it != in_windows.end(); ++it, ++jt) {
    ASSERT_EQ(it->first, jt->first);
    ASSERT_GE(it->second, 1);
  }
}

std::vector<double> thirds(double lo, double hi) {
  return {lo, lo + (hi - lo) / 3, lo + 2 * (hi - lo) / 3, hi};
}

// Everything a window read returns, bit for bit.
void expect_same_read(const TerrainSamples& a, const TerrainSamples& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.grid_col0, b.grid_col0);
  EXPECT_EQ(a.grid_row0, b.grid_row0);
  EXPECT_EQ(a.grid_cols, b.grid_cols);
  EXPECT_EQ(a.grid_rows, b.grid_rows);
  EXPECT_EQ(a.post_index, b.post_index);
  EXPECT_EQ(a.point_flags, b.point_flags);
  EXPECT_EQ(a.domain, b.domain);
  EXPECT_EQ(a.nodata_skipped, b.nodata_skipped);
  EXPECT_EQ(a.invalid_skipped, b.invalid_skipped);
  EXPECT_EQ(a.duplicates_skipped, b.duplicates_skipped);
  ASSERT_EQ(a.skipped.size(), b.skipped.size());
  for (std::size_t i = 0; i < a.skipped.size(); ++i) {
    EXPECT_EQ(a.skipped[i].at, b.skipped[i].at);
    EXPECT_EQ(a.skipped[i].fault, b.skipped[i].fault);
  }
  EXPECT_EQ(a.unlocated_skipped, b.unlocated_skipped);
}

// Seeded random windows: inside, straddling the edge, outside, degenerate (a line).
// One TerrainWindowReader reads them all again, in the same order: each read is what
// read_terrain_window returned for it.
void check_random_windows(const TerrainInput& in, const std::string& working, const TerrainSamples& full,
                          const Box2& ext, std::uint64_t seed, int n) {
  test::Rng rng(seed);
  std::vector<Box2> windows;
  std::vector<TerrainSamples> reads;
  for (int k = 0; k < n; ++k) {
    const double w = ext.width() * rng.uniform(0.02, 0.6), h = ext.height() * rng.uniform(0.02, 0.6);
    const double x = rng.uniform(ext.min_x - 0.3 * w, ext.max_x - 0.7 * w);
    const double y = rng.uniform(ext.min_y - 0.3 * h, ext.max_y - 0.7 * h);
    Box2 b{x, y, x + w, y + h};
    if (k % 5 == 4) b.max_x = b.min_x;  // a vertical line
    const TerrainSamples s = read_terrain_window(in, {}, working, b, "skip");
    expect_window_matches(full, s, b, "random window " + std::to_string(k));
    windows.push_back(b);
    reads.push_back(s);
  }
  const Box2 outside{ext.max_x + ext.width(), ext.min_y, ext.max_x + 2 * ext.width(), ext.max_y};
  const TerrainSamples none = read_terrain_window(in, {}, working, outside, "skip");
  EXPECT_TRUE(none.points.empty());
  EXPECT_EQ(none.domain, full.domain);
  const TerrainSamples empty = read_terrain_window(in, {}, working, Box2{}, "skip");
  EXPECT_TRUE(empty.points.empty());
  windows.push_back(outside);
  reads.push_back(none);
  windows.push_back(Box2{});
  reads.push_back(empty);
  // The infinite window and the extent are everything, counts included.
  const double inf = std::numeric_limits<double>::infinity();
  for (const Box2& b : {Box2{-inf, -inf, inf, inf}, ext}) {
    const TerrainSamples all = read_terrain_window(in, {}, working, b, "skip");
    expect_window_matches(full, all, b, "everything");
    EXPECT_EQ(all.nodata_skipped, full.nodata_skipped);
    EXPECT_EQ(all.invalid_skipped, full.invalid_skipped);
    EXPECT_EQ(all.duplicates_skipped, full.duplicates_skipped);
    windows.push_back(b);
    reads.push_back(all);
  }
  TerrainWindowReader reader(in, {}, working, "skip");
  for (std::size_t k = 0; k < windows.size(); ++k) {
    SCOPED_TRACE("the same window from one reader, " + std::to_string(k));
    expect_same_read(reader.read(windows[k]), reads[k]);
  }
}

// terrain_outline is read_terrain's domain bit for bit; terrain_extent holds every
// sample.
Box2 check_outline_and_extent(const TerrainInput& in, const std::string& working,
                              const TerrainSamples& full) {
  EXPECT_EQ(terrain_outline(in, {}, working), full.domain);
  const Box2 ext = terrain_extent(in, {}, working);
  const Box2 b = bbox(full.points);
  EXPECT_LE(ext.min_x, b.min_x);
  EXPECT_LE(ext.min_y, b.min_y);
  EXPECT_GE(ext.max_x, b.max_x);
  EXPECT_GE(ext.max_y, b.max_y);
  return ext;
}

// ---------------------------------------------------------------------------------
// raster_lattice

TEST(RasterLattice, VolcanoLocalCrsPostsAreOnTheLattice) {
  const TerrainInput in = test::terrain(test::shared("volcano_dem.tif"));
  const TerrainInfo info = inspect_terrain(in, {});
  EXPECT_EQ(info.geotransform, (std::array<double, 6>{0, 10, 0, 870, 0, -10}));
  const auto l = raster_lattice(info, info.crs_wkt);
  ASSERT_TRUE(l);
  EXPECT_EQ(l->x_first, 5.0);
  EXPECT_EQ(l->y_first, 5.0);
  EXPECT_EQ(l->dx, 10.0);
  EXPECT_EQ(l->dy, 10.0);
  EXPECT_EQ(l->cols, 61);
  EXPECT_EQ(l->rows, 87);
  const TerrainSamples s = read_terrain(in, {}, info.crs_wkt, "skip");
  for (int r = 0; r < 87; ++r)
    for (int c = 0; c < 61; ++c) {
      const Vec3& p = s.points[s.post_index[std::size_t(r) * 61 + c]];
      ASSERT_EQ(p.x, l->x_first + c * l->dx);
      ASSERT_EQ(p.y, l->y_first + (86 - r) * l->dy);
    }
}

TEST(RasterLattice, OnlyForTheSameCrsAndNoRotation) {
  const TerrainInput rockies = test::terrain(test::shared("rockies_north_prism_dem.tif"));
  const TerrainInfo info = inspect_terrain(rockies, {});
  EXPECT_FALSE(raster_lattice(info, crs_of("EPSG:32613")));
  const auto ll = raster_lattice(info, crs_of("EPSG:4326"));
  ASSERT_TRUE(ll);
  EXPECT_NEAR(ll->x_first, -111.0, 1e-12);
  EXPECT_NEAR(ll->y_first, 41.5208333333 + 1.0 / 48, 1e-9);
  EXPECT_EQ(ll->dx, 1.0 / 24);

  const TerrainInfo pts = inspect_terrain(lidar_csv(), {});
  EXPECT_FALSE(raster_lattice(pts, lidar_crs()));

  test::TempDir dir;
  const double rot[6] = {1000, 10, 2, 5000, 1, -10};
  test::write_geotiff(dir.file("rot.tif"), 3, 2, {1, 2, 3, 4, 5, 6}, rot, test::epsg_wkt(32613));
  EXPECT_FALSE(raster_lattice(inspect_terrain(test::terrain(dir.file("rot.tif")), {}), crs_of("EPSG:32613")));

  // Columns running west and rows running north: the south-west post is column 3, row 0.
  const double flip[6] = {1000, -10, 0, 0, 0, 10};
  test::write_geotiff(dir.file("flip.tif"), 4, 3, std::vector<double>(12, 1.0), flip, test::epsg_wkt(32613));
  const TerrainInput fin = test::terrain(dir.file("flip.tif"));
  const auto fl = raster_lattice(inspect_terrain(fin, {}), crs_of("EPSG:32613"));
  ASSERT_TRUE(fl);
  EXPECT_EQ(fl->x_first, 965.0);
  EXPECT_EQ(fl->y_first, 5.0);
  EXPECT_EQ(fl->dx, 10.0);
  EXPECT_EQ(fl->dy, 10.0);
  const Box2 b = bbox(read_terrain(fin, {}, crs_of("EPSG:32613"), "fail").points);
  EXPECT_EQ(b.min_x, fl->x_first);
  EXPECT_EQ(b.min_y, fl->y_first);
}

// ---------------------------------------------------------------------------------
// A generated projected GeoTIFF in EPSG:32633: fractal heights, a nodata block and
// one NaN, on a 20 m lattice whose posts are exact doubles.

struct Utm33Dem {
  test::TempDir dir;
  TerrainInput in;
  static constexpr int kCols = 71, kRows = 52;
  Utm33Dem() {
    const test::Grid g = test::fractal_grid(kCols, kRows, 20, 33, 300);
    std::vector<double> z = g.z;
    for (int r = 10; r < 16; ++r)
      for (int c = 30; c < 41; ++c) z[std::size_t(r) * kCols + c] = -9999;
    z[std::size_t(40) * kCols + 7] = std::numeric_limits<double>::quiet_NaN();
    const double gt[6] = {400000, 20, 0, 5100000, 0, -20};
    test::write_geotiff(dir.file("utm33.tif"), kCols, kRows, z, gt, test::epsg_wkt(32633), -9999.0);
    in = test::terrain(dir.file("utm33.tif"));
  }
};

TEST(TerrainWindow, GeneratedUtm33RasterOnItsLattice) {
  Utm33Dem dem;
  const std::string& utm33 = crs_of("EPSG:32633");
  const TerrainInfo info = inspect_terrain(dem.in, {});
  const auto l = raster_lattice(info, utm33);
  ASSERT_TRUE(l);
  EXPECT_EQ(l->x_first, 400010.0);
  EXPECT_EQ(l->y_first, 5100000.0 - 20 * Utm33Dem::kRows + 10);
  const TerrainSamples full = read_terrain(dem.in, {}, utm33, "skip");
  EXPECT_EQ(full.nodata_skipped, 66u);
  EXPECT_EQ(full.invalid_skipped, 1u);
  for (int r = 0; r < Utm33Dem::kRows; ++r)
    for (int c = 0; c < Utm33Dem::kCols; ++c) {
      const std::uint32_t k = full.post_index[std::size_t(r) * Utm33Dem::kCols + c];
      if (k == kNone) continue;
      ASSERT_EQ(full.points[k].x, l->x_first + c * l->dx);
      ASSERT_EQ(full.points[k].y, l->y_first + (Utm33Dem::kRows - 1 - r) * l->dy);
    }
  const Box2 ext = check_outline_and_extent(dem.in, utm33, full);
  EXPECT_EQ(ext, info.extent);  // same CRS: the exact box of the posts
  EXPECT_EQ(ext.min_x, l->x_first);
  EXPECT_EQ(ext.min_y, l->y_first);

  // Window lines through posts (as a snapped tiling makes them): the posts on a line
  // come back in both windows.
  const auto px = [&](int i) { return l->x_first + i * l->dx; };
  const auto py = [&](int j) { return l->y_first + j * l->dy; };
  check_split(dem.in, utm33, {px(0), px(23), px(47), px(70)}, {py(0), py(17), py(34), py(51)}, full);
  check_split(dem.in, utm33, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(dem.in, utm33, full, ext, 3301, 30);

  // A window on one post line: exactly that column.
  const Box2 line{px(23), py(0), px(23), py(51)};
  const TerrainSamples col = read_terrain_window(dem.in, {}, utm33, line, "skip");
  expect_window_matches(full, col, line, "post line");
  EXPECT_EQ(col.points.size(), std::size_t(Utm33Dem::kRows));
  // The sub-grid read is the window plus a margin, not the raster.
  EXPECT_LE(col.grid_cols, 8);
}

TEST(TerrainWindow, Utm33RasterReprojectedHasNoLatticeButExactWindows) {
  Utm33Dem dem;
  const std::string& utm34 = crs_of("EPSG:32634");
  EXPECT_FALSE(raster_lattice(inspect_terrain(dem.in, {}), utm34));
  const TerrainSamples full = read_terrain(dem.in, {}, utm34, "skip");
  const Box2 ext = check_outline_and_extent(dem.in, utm34, full);
  check_split(dem.in, utm34, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(dem.in, utm34, full, ext, 3401, 20);
}

TEST(TerrainWindow, RasterCountsReferToTheWindowAndFailOnlyThere) {
  Utm33Dem dem;
  const std::string& utm33 = crs_of("EPSG:32633");
  const auto l = *raster_lattice(inspect_terrain(dem.in, {}), utm33);
  // Raster row r is lattice row (kRows - 1 - r).
  const auto post = [&](int c, int r) {
    return Vec2{l.x_first + c * l.dx, l.y_first + (Utm33Dem::kRows - 1 - r) * l.dy};
  };
  // The nodata block: columns 30..40, rows 10..15; a window over its west half.
  const Vec2 a = post(30, 15), b = post(35, 10);
  const Box2 nd{a.x, a.y, b.x, b.y};
  const TerrainSamples s = read_terrain_window(dem.in, {}, utm33, nd, "fail");
  EXPECT_TRUE(s.points.empty());
  EXPECT_EQ(s.nodata_skipped, 36u);
  EXPECT_EQ(s.invalid_skipped, 0u);
  // Sub-grid indices: the block posts are kNone.
  for (std::uint32_t k : s.post_index) EXPECT_EQ(k, kNone);
  // The NaN post (column 7, row 40): counted in a window holding it, fatal with fail.
  const Vec2 n = post(7, 40);
  const Box2 around{n.x - 30, n.y - 30, n.x + 30, n.y + 30};
  const TerrainSamples skip = read_terrain_window(dem.in, {}, utm33, around, "skip");
  EXPECT_EQ(skip.invalid_skipped, 1u);
  EXPECT_EQ(skip.points.size(), 8u);
  ASSERT_EQ(skip.skipped.size(), 1u);  // listed with its position
  EXPECT_EQ(skip.skipped[0].at, n);
  EXPECT_EQ(skip.skipped[0].fault, SkippedSample::Fault::invalid_height);
  expect_input_error([&] { read_terrain_window(dem.in, {}, utm33, around, "fail"); },
                     {"utm33.tif", "column 7, row 40", "on_bad_sample: fail"});
  EXPECT_NO_THROW(read_terrain_window(dem.in, {}, utm33, nd, "fail"));
  EXPECT_THROW(read_terrain_window(dem.in, {}, utm33, nd, "maybe"), ConfigError);
  EXPECT_THROW(TerrainWindowReader(dem.in, {}, utm33, "maybe"), ConfigError);
  // One reader: the bad window fails, and the reader goes on reading the next ones.
  TerrainWindowReader reader(dem.in, {}, utm33, "fail");
  expect_input_error([&] { reader.read(around); }, {"utm33.tif", "column 7, row 40", "on_bad_sample: fail"});
  EXPECT_EQ(reader.read(nd).nodata_skipped, 36u);
  expect_input_error([&] { reader.read(around); }, {"utm33.tif", "column 7, row 40"});
}

// ---------------------------------------------------------------------------------
// Shared real data

TEST(TerrainWindow, RockiesDemToUtm13) {
  const TerrainInput in = test::terrain(test::shared("rockies_north_prism_dem.tif"));
  const std::string& utm13 = crs_of("EPSG:32613");
  const TerrainSamples full = read_terrain(in, {}, utm13, "skip");
  const Box2 ext = check_outline_and_extent(in, utm13, full);
  const Box2 b = bbox(full.points);
  // Tight: apply_bounds plus the edge posts, not a loose box.
  EXPECT_NEAR(ext.min_x, b.min_x, 1.0);
  EXPECT_NEAR(ext.max_x, b.max_x, 1.0);
  EXPECT_NEAR(ext.min_y, b.min_y, 1.0);
  EXPECT_NEAR(ext.max_y, b.max_y, 1.0);
  check_split(in, utm13, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, utm13, full, ext, 1301, 20);
}

TEST(TerrainWindow, VolcanoLocalCrs) {
  const TerrainInput in = test::terrain(test::shared("volcano_dem.tif"));
  const std::string crs = inspect_terrain(in, {}).crs_wkt;
  const TerrainSamples full = read_terrain(in, {}, crs, "skip");
  const Box2 ext = check_outline_and_extent(in, crs, full);
  EXPECT_EQ(ext, (Box2{5, 5, 605, 865}));
  check_split(in, crs, {5, 205, 405, 605}, {5, 295, 585, 865}, full);
  check_split(in, crs, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, crs, full, ext, 901, 20);
  expect_input_error([&] { read_terrain_window(in, {}, crs_of("EPSG:32613"), ext, "skip"); },
                     {"volcano_dem.tif", "local engineering CRS"});
  expect_input_error([&] { terrain_outline(in, {}, crs_of("EPSG:32613")); }, {"local engineering CRS"});
}

TEST(TerrainWindow, LidarCsvWithCrsOverride) {
  const TerrainInput in = lidar_csv();
  const TerrainSamples full = read_terrain(in, {}, lidar_crs(), "skip");
  const Box2 ext = check_outline_and_extent(in, lidar_crs(), full);
  EXPECT_EQ(ext, bbox(full.points));  // exact for points
  check_split(in, lidar_crs(), thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, lidar_crs(), full, ext, 2201, 15);
  // The duplicated x,y keeps the first z in file order in a window too.
  const Box2 dup{596662.5, 243703.5, 596663.5, 243704.5};
  const TerrainSamples d = read_terrain_window(in, {}, lidar_crs(), dup, "skip");
  expect_window_matches(full, d, dup, "duplicate");
  EXPECT_EQ(d.duplicates_skipped, 1u);
  int found = 0;
  for (const Vec3& p : d.points)
    if (p.x == 596663.0 && p.y == 243703.90625) {
      ++found;
      EXPECT_NEAR(p.z, 83.35, 0.01);
    }
  EXPECT_EQ(found, 1);
}

TEST(TerrainWindow, LidarGeoPackageSpatialFilterKeepsFileOrder) {
  // GeoPackage: the R-tree filter returns features in its own order; the reader
  // restores file (fid) order.
  const TerrainInput in = test::terrain(test::shared("cgal_b9_lidar.gpkg"), "points");
  const TerrainSamples full = read_terrain(in, {}, lidar_crs(), "skip");
  const Box2 ext = check_outline_and_extent(in, lidar_crs(), full);
  check_split(in, lidar_crs(), thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, lidar_crs(), full, ext, 2301, 10);
}

// Points in lon/lat read into UTM: the spatial filter goes through the inverse
// transform; heights from an attribute, multipoints, duplicates and a null height.
TEST(TerrainWindow, ReprojectedPointsWithBadSamples) {
  test::TempDir dir;
  test::Rng rng(77);
  std::vector<test::TestFeature> feats;
  const auto h = [&] { return fmt::format("{:.3f}", rng.uniform(1000, 2000)); };
  for (int i = 0; i < 1500; ++i) {
    const double x = rng.uniform(-105.2, -104.8), y = rng.uniform(44.8, 45.2);
    feats.push_back({fmt::format("POINT ({:.9f} {:.9f})", x, y), {h()}});
    if (i % 100 == 7) feats.push_back({fmt::format("POINT ({:.9f} {:.9f})", x, y), {h()}});  // duplicate
    if (i % 250 == 3)
      feats.push_back(
          {fmt::format("MULTIPOINT (({:.9f} {:.9f}), ({:.9f} {:.9f}))", x + 1e-4, y, x, y + 1e-4), {h()}});
  }
  feats.push_back({"POINT (-105.0 45.0)", {""}});  // null height
  test::write_layer(dir.file("pts.gpkg"), "pts", test::epsg_wkt(4326), wkbUnknown,
                    {{"h", test::TestField::Type::real}}, feats);
  const TerrainInput in = test::terrain(dir.file("pts.gpkg"), "", [](TerrainInput& t) { t.z_field = "h"; });
  const std::string& utm13 = crs_of("EPSG:32613");
  const TerrainSamples full = read_terrain(in, {}, utm13, "skip");
  EXPECT_EQ(full.duplicates_skipped, 15u);
  EXPECT_EQ(full.invalid_skipped, 1u);
  const Box2 ext = check_outline_and_extent(in, utm13, full);
  EXPECT_EQ(ext, bbox(full.points));
  check_split(in, utm13, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, utm13, full, ext, 7701, 20);

  // The null height at (-105, 45) lies near the centre: counted there, fatal with fail.
  const Vec2 c = Transform(crs_of("EPSG:4326"), utm13).apply(Vec2{-105.0, 45.0}, "test");
  const Box2 around{c.x - 10, c.y - 10, c.x + 10, c.y + 10};
  EXPECT_EQ(read_terrain_window(in, {}, utm13, around, "skip").invalid_skipped, 1u);
  expect_input_error([&] { read_terrain_window(in, {}, utm13, around, "fail"); },
                     {"pts.gpkg:pts fid", "z_field 'h' is null", "on_bad_sample: fail"});
  const Box2 corner{ext.min_x, ext.min_y, ext.min_x + 1000, ext.min_y + 1000};
  EXPECT_NO_THROW(read_terrain_window(in, {}, utm13, corner, "fail"));
}

TEST(TerrainWindow, PointFeatureWithoutPositionFailsEveryWindowWithFail) {
  test::TempDir dir;
  test::write_layer(dir.file("p.gpkg"), "pts", test::epsg_wkt(32613), wkbPoint25D, {},
                    {{"POINT Z (0 0 1)", {}}, {"POINT Z (10 0 2)", {}}, {"", {}}, {"POINT Z (0 10 3)", {}}});
  const TerrainInput in = test::terrain(dir.file("p.gpkg"));
  const std::string& utm13 = crs_of("EPSG:32613");
  const Box2 w{-1, -1, 1, 1};
  const TerrainSamples s = read_terrain_window(in, {}, utm13, w, "skip");
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_EQ(s.points[0], (Vec3{0, 0, 1}));
  EXPECT_EQ(s.invalid_skipped, 0u);
  EXPECT_EQ(s.domain.size(), 3u);
  expect_input_error([&] { read_terrain_window(in, {}, utm13, w, "fail"); },
                     {"p.gpkg:pts fid 3: no geometry (on_bad_sample: fail)"});
}

// GeoJSON ids out of file order: a filtered read could not be put back in file order
// by fid, so the reader scans the layer (still keeping only the window's points).
TEST(TerrainWindow, PointsWhoseFidsAreNotInFileOrder) {
  test::TempDir dir;
  test::Rng rng(5);
  std::string json = R"({"type": "FeatureCollection", "features": [)";
  std::vector<int> ids(400);
  for (int i = 0; i < 400; ++i) ids[i] = (i * 7919) % 400 + 1;  // a permutation of 1..400
  for (int i = 0; i < 400; ++i) {
    double x = 500000 + rng.uniform(0, 1000), y = 4500000 + rng.uniform(0, 1000);
    if (i == 300) x = 500500, y = 4500500;  // duplicate of the earlier feature 100
    if (i == 100) x = 500500, y = 4500500;
    json += fmt::format(R"({}{{"type": "Feature", "id": {}, "properties": {{}}, )"
                        R"("geometry": {{"type": "Point", "coordinates": [{:.6f}, {:.6f}, {}]}}}})",
                        i ? ", " : "", ids[i], x, y, i);
  }
  json += "]}";
  std::ofstream(dir.file("pts.geojson")) << json;
  const TerrainInput in =
      test::terrain(dir.file("pts.geojson"), "", [](TerrainInput& t) { t.crs = "EPSG:32613"; });
  const std::string& utm13 = crs_of("EPSG:32613");
  const TerrainSamples full = read_terrain(in, {}, utm13, "skip");
  ASSERT_EQ(full.duplicates_skipped, 1u);
  const Box2 ext = check_outline_and_extent(in, utm13, full);
  check_split(in, utm13, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, utm13, full, ext, 501, 10);
  const Box2 dup{500499, 4500499, 500501, 4500501};
  const TerrainSamples d = read_terrain_window(in, {}, utm13, dup, "skip");
  ASSERT_EQ(d.points.size(), 1u);
  EXPECT_EQ(d.points[0].z, 100.0);  // the first in the file, not the lower id
  EXPECT_EQ(d.duplicates_skipped, 1u);
}

// Windows of point layers come from the index the outline's pass builds
// (point_index.hpp): the same samples, counts, faults and errors as the OGR reading
// of the same points from a GeoPackage filtered with its R-tree (the path a layer with
// a spatial filter takes when the index cannot be written; TNM_TEST_NO_POINT_INDEX=1).
TEST(TerrainWindow, CsvWindowsFromTheIndexMatchTheGeoPackagesFilteredReads) {
  test::TempDir dir;
  test::Rng rng(4242);
  std::string csv = "x,y,h\n";
  std::vector<test::TestFeature> feats;
  const auto row = [&](const std::string& x, const std::string& y, const std::string& h) {
    csv += x + "," + y + "," + h + "\n";
    feats.push_back({fmt::format("POINT ({} {})", x, y), {h}});
  };
  std::vector<std::pair<std::string, std::string>> placed;
  for (int i = 0; i < 6000; ++i) {
    std::string x = fmt::format("{:.9f}", rng.uniform(-105.2, -104.8));
    std::string y = fmt::format("{:.9f}", rng.uniform(44.8, 45.2));
    std::string h = fmt::format("{:.3f}", rng.uniform(1000, 2000));
    if (i % 400 == 17) h = "abc";
    if (i % 400 == 33) h = "nan";
    if (i % 400 == 71) h = "";
    if (i % 300 == 50 && !placed.empty()) std::tie(x, y) = placed[placed.size() / 2];  // a duplicate x,y
    placed.emplace_back(x, y);
    row(x, y, h);
  }
  std::ofstream(dir.file("pts.csv")) << csv;
  test::write_layer(dir.file("pts.gpkg"), "pts", test::epsg_wkt(4326), wkbPoint,
                    {{"h", test::TestField::Type::string}}, feats);
  const auto input = [&](const char* name) {
    return test::terrain(dir.file(name), "", [](TerrainInput& t) {
      t.z_field = "h";
      t.crs = "EPSG:4326";
    });
  };
  std::filesystem::copy_file(dir.file("pts.gpkg"), dir.file("indexed.gpkg"));
  const TerrainInput in = input("pts.csv"), gpkg = input("pts.gpkg"), indexed = input("indexed.gpkg");
  const std::string& utm13 = crs_of("EPSG:32613");
  const auto index_of = [&](const TerrainInput& t) {
    io_detail::OpenedTerrain o = io_detail::open_terrain(t, t.path);
    return io_detail::input_shape(o.input, t.path, utm13, o)->points.index;
  };
  EXPECT_TRUE(index_of(in));
  EXPECT_TRUE(index_of(indexed));
  ::setenv("TNM_TEST_NO_POINT_INDEX", "1", 1);
  EXPECT_FALSE(index_of(gpkg));
  ::unsetenv("TNM_TEST_NO_POINT_INDEX");
  EXPECT_TRUE(index_of(in));  // only a layer with a spatial filter may go without
  const TerrainSamples full = read_terrain(in, {}, utm13, "skip");
  EXPECT_EQ(full.invalid_skipped, 45u);
  EXPECT_GT(full.duplicates_skipped, 15u);
  const Box2 ext = check_outline_and_extent(in, utm13, full);
  check_split(in, utm13, thirds(ext.min_x, ext.max_x), thirds(ext.min_y, ext.max_y), full);
  check_random_windows(in, utm13, full, ext, 4243, 12);
  const TerrainInfo a = inspect_terrain(in, {}), b = inspect_terrain(gpkg, {});
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.extent, b.extent);

  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Box2> windows = {{-inf, -inf, inf, inf}, ext};
  for (int k = 0; k < 30; ++k) {
    const double w = ext.width() * rng.uniform(0.05, 0.5), h = ext.height() * rng.uniform(0.05, 0.5);
    const double x = rng.uniform(ext.min_x - 0.2 * w, ext.max_x - 0.8 * w);
    const double y = rng.uniform(ext.min_y - 0.2 * h, ext.max_y - 0.8 * h);
    windows.push_back({x, y, x + w, y + h});
  }
  bool some_bad = false, some_clean = false;
  for (std::size_t k = 0; k < windows.size(); ++k) {
    SCOPED_TRACE("window " + std::to_string(k));
    const TerrainSamples c = read_terrain_window(in, {}, utm13, windows[k], "skip");
    const TerrainSamples g = read_terrain_window(gpkg, {}, utm13, windows[k], "skip");
    const TerrainSamples x = read_terrain_window(indexed, {}, utm13, windows[k], "skip");
    ASSERT_EQ(c.points, g.points);
    ASSERT_EQ(x.points, g.points);
    EXPECT_EQ(x.skipped.size(), g.skipped.size());
    EXPECT_EQ(c.invalid_skipped, g.invalid_skipped);
    EXPECT_EQ(c.duplicates_skipped, g.duplicates_skipped);
    ASSERT_EQ(c.skipped.size(), g.skipped.size());
    for (std::size_t i = 0; i < c.skipped.size(); ++i) {
      EXPECT_EQ(c.skipped[i].at, g.skipped[i].at) << i;
      EXPECT_EQ(c.skipped[i].fault, g.skipped[i].fault) << i;
    }
    // With fail, the same first fault in file order fails both (the messages differ
    // only where a CSV's empty text is a GeoPackage's null).
    std::string ce, ge;
    try {
      read_terrain_window(in, {}, utm13, windows[k], "fail");
    } catch (const InputError& e) {
      ce = e.what();
    }
    try {
      read_terrain_window(gpkg, {}, utm13, windows[k], "fail");
    } catch (const InputError& e) {
      ge = e.what();
    }
    EXPECT_EQ(ce.empty(), ge.empty());
    (ce.empty() ? some_clean : some_bad) = true;
    if (!ce.empty()) {
      EXPECT_THAT(ce, HasSubstr("pts.csv:pts fid "));
      EXPECT_THAT(ce, HasSubstr("(on_bad_sample: fail)"));
      const std::string fid = ge.substr(ge.find(" fid ")).substr(0, ge.substr(ge.find(" fid ")).find(':'));
      EXPECT_THAT(ce, HasSubstr(fid + ":")) << ge;
    }
  }
  EXPECT_TRUE(some_bad);
  EXPECT_TRUE(some_clean);
  // The first bad height of the file, alone in its window.
  const Vec2 p = Transform(crs_of("EPSG:4326"), utm13)
                     .apply(Vec2{std::stod(placed[17].first), std::stod(placed[17].second)}, "test");
  expect_input_error(
      [&] {
        read_terrain_window(in, {}, utm13, {p.x - 1e-3, p.y - 1e-3, p.x + 1e-3, p.y + 1e-3}, "fail");
      },
      {"pts.csv:pts fid 18: z_field 'h' is not a number ('abc') (on_bad_sample: fail)"});
}

// Tiles read their windows concurrently: each call is independent and the shared
// outline cache is filled once.
TEST(TerrainWindow, ConcurrentWindowReadsMatchSerial) {
  const std::vector<TerrainInput> inputs = {test::terrain(test::shared("rockies_north_prism_dem.tif")),
                                            test::terrain(test::shared("cgal_b9_lidar.gpkg"), "ground")};
  const std::vector<std::string> crs = {crs_of("EPSG:32613"), lidar_crs()};
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const TerrainSamples full = read_terrain(inputs[k], {}, crs[k], "skip");
    const Box2 ext = bbox(full.points);
    std::vector<Box2> windows;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        windows.push_back({ext.min_x + i * ext.width() / 4, ext.min_y + j * ext.height() / 4,
                           ext.min_x + (i + 1) * ext.width() / 4, ext.min_y + (j + 1) * ext.height() / 4});
    std::vector<TerrainSamples> got(windows.size());
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (std::size_t w = t; w < windows.size(); w += 4)
          got[w] = read_terrain_window(inputs[k], {}, crs[k], windows[w], "skip");
      });
    for (auto& t : threads) t.join();
    for (std::size_t w = 0; w < windows.size(); ++w)
      expect_window_matches(full, got[w], windows[w], "concurrent window " + std::to_string(w));
  }
}

// ---------------------------------------------------------------------------------
// Memory and time

// A 40,000 x 40,000 sparse GeoTIFF (no block written): reading it whole would need
// tens of GB; a window read and the outline must not notice its size.
TEST(TerrainWindow, WindowReadMemoryFollowsTheWindow) {
  test::TempDir dir;
  const std::string path = dir.file("huge.tif");
  {
    GDALAllRegister();
    const char* opts[] = {"TILED=YES", "SPARSE_OK=TRUE", nullptr};
    GDALDatasetUniquePtr ds(GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        path.c_str(), 40000, 40000, 1, GDT_Float32, const_cast<char**>(opts)));
    ASSERT_TRUE(ds);
    double gt[6] = {300000, 5, 0, 5300000, 0, -5};
    ds->SetGeoTransform(gt);
    OGRSpatialReference srs;
    srs.importFromEPSG(32633);
    ds->SetSpatialRef(&srs);
  }
  ASSERT_LT(std::filesystem::file_size(path), 20u << 20);
  const TerrainInput in = test::terrain(path);
  const std::string& utm33 = crs_of("EPSG:32633");
  const std::size_t rss0 = peak_rss_bytes();
  Timer t;
  const Box2 ext = terrain_extent(in, {}, utm33);
  const std::vector<Vec2> outline = terrain_outline(in, {}, utm33);
  const Box2 w{ext.min_x + 1000, ext.min_y + 1000, ext.min_x + 2000, ext.min_y + 2000};
  const TerrainSamples s = read_terrain_window(in, {}, utm33, w, "skip");
  const double secs = t.seconds();
  const std::size_t rss1 = peak_rss_bytes();
  std::cout << "[ time ] 40000 x 40000 sparse raster: extent + outline + 201 x 201 window " << secs
            << " s, peak RSS +" << (rss1 - rss0) / 1e6 << " MB\n";
  EXPECT_EQ(s.points.size(), 201u * 201u);
  EXPECT_LE(s.post_index.size(), 210u * 210u);
  EXPECT_EQ(outline.size(), 4u * 39999u);
  EXPECT_LT(rss1 - rss0, std::size_t{200} << 20);
}

TEST(TerrainWindow, JacksboroSixteenthVersusWhole) {
  const TerrainInput in = test::terrain(test::shared("jacksboro_dem.tif"));
  const std::string& utm16 = crs_of("EPSG:32616");
  terrain_outline(in, {}, utm16);  // warm the outline cache (once per job)
  Timer t;
  const TerrainSamples full = read_terrain(in, {}, utm16, "skip");
  const double whole = t.seconds();
  const Box2 ext = terrain_extent(in, {}, utm16);
  const Box2 w{ext.min_x + ext.width() / 4, ext.min_y + ext.height() / 4, ext.min_x + ext.width() / 2,
               ext.min_y + ext.height() / 2};
  t.reset();
  const TerrainSamples part = read_terrain_window(in, {}, utm16, w, "skip");
  const double window = t.seconds();
  std::cout << "[ time ] jacksboro_dem.tif -> EPSG:32616: whole " << whole << " s (" << full.points.size()
            << " posts), 1/16 window " << window << " s (" << part.points.size() << " posts, sub-grid "
            << part.grid_cols << " x " << part.grid_rows << ")\n";
  expect_window_matches(full, part, w, "jacksboro 1/16");
  EXPECT_NEAR(double(part.points.size()) / full.points.size(), 1.0 / 16, 0.01);
}

}  // namespace
}  // namespace tnm
