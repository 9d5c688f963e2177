// `tnm render` on the synthetic tiled store: the PNG has the requested size, is not
// blank, shows the networks where they run, compares two levels at one scale, and is
// the same bytes every time.
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "qa/histogram_png.hpp"
#include "qa/level_canvas.hpp"
#include "qa/render_store.hpp"
#include "qa_fixtures.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {
namespace fs = std::filesystem;

// A PNG read back through GDAL: size and RGB bytes.
RgbImage read_png(const fs::path& file) {
  GDALAllRegister();
  GDALDatasetUniquePtr ds(GDALDataset::Open(file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  EXPECT_TRUE(ds) << file;
  if (!ds) return {};
  EXPECT_EQ(ds->GetRasterCount(), 3);
  RgbImage img(ds->GetRasterXSize(), ds->GetRasterYSize());
  std::vector<std::uint8_t> band(static_cast<std::size_t>(img.width()) * img.height());
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(ds->GetRasterBand(b + 1)->RasterIO(GF_Read, 0, 0, img.width(), img.height(), band.data(),
                                                 img.width(), img.height(), GDT_Byte, 0, 0, nullptr),
              CE_None);
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        Rgb c = img.get(x, y);
        const std::uint8_t v = band[static_cast<std::size_t>(y) * img.width() + x];
        (b == 0 ? c.r : b == 1 ? c.g : c.b) = v;
        img.set(x, y, c);
      }
  }
  return img;
}

// Standard deviation of the grey values and the share of pixels that are not background.
std::pair<double, double> pixel_stats(const RgbImage& img) {
  double s = 0, s2 = 0, fg = 0;
  const double n = static_cast<double>(img.width()) * img.height();
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const Rgb c = img.get(x, y);
      const double g = (c.r + c.g + c.b) / 3.0;
      s += g;
      s2 += g * g;
      fg += !(c == kBackground);
    }
  return {std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n))), fg / n};
}

// Whether a pixel within `r` of (col, row) has colour c.
bool colour_near(const RgbImage& img, double col, double row, Rgb c, int r = 1) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (img.get(static_cast<int>(std::floor(col)) + dx, static_cast<int>(std::floor(row)) + dy) == c)
        return true;
  return false;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

class QaRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::QaTempDir("render");
    job_ = new test::SyntheticJob(test::build_synthetic_job(dir_->path(), true));
  }
  static void TearDownTestSuite() {
    delete job_;
    delete dir_;
  }
  static test::QaTempDir* dir_;
  static test::SyntheticJob* job_;
};
test::QaTempDir* QaRender::dir_ = nullptr;
test::SyntheticJob* QaRender::job_ = nullptr;

TEST_F(QaRender, PngHasTheSizeAndShowsTerrainAndNetworks) {
  const Manifest m = read_manifest(job_->store);
  const Box2 extent = store_extent(job_->store, m);
  RenderRequest req;
  req.levels = {3};
  req.width = 480;
  const fs::path out = dir_->path() / "finest.png";
  write_png(render_store(job_->store, req), out);
  const RgbImage img = read_png(out);
  const auto [w, h] = panel_size(extent, 480);
  EXPECT_EQ(img.width(), 480);
  EXPECT_EQ(img.height(), h);
  EXPECT_NEAR(img.height(), 480 * extent.height() / extent.width(), 1);
  const auto [stddev, covered] = pixel_stats(img);
  EXPECT_GT(stddev, 15.0);   // shaded relief, not a flat fill
  EXPECT_GT(covered, 0.95);  // the DEM covers its tiling grid

  // Network pixels where the networks run: the river's digitized vertices (not near the
  // bridge marker or the label box) are water blue, the road's black, the lake is filled.
  const LevelCanvas frame(extent, w, h);
  const Rgb water = network_colour(NetworkClass::river), road = network_colour(NetworkClass::road);
  int river_hits = 0, river_tested = 0;
  for (const Vec2& p : job_->river) {
    const double col = frame.to_col(p.x), row = frame.to_row(p.y);
    if (std::hypot(p.x - job_->crossing.x, p.y - job_->crossing.y) < 40 || (col < 200 && row < 30)) continue;
    if (col < 1 || row < 1 || col > w - 2 || row > h - 2) continue;
    ++river_tested;
    river_hits += colour_near(img, col, row, water);
  }
  EXPECT_GE(river_tested, 8);
  EXPECT_EQ(river_hits, river_tested);
  int road_hits = 0, road_tested = 0;
  for (const Vec2& p : job_->road) {
    if (std::hypot(p.x - job_->crossing.x, p.y - job_->crossing.y) < 40) continue;
    const double col = frame.to_col(p.x), row = frame.to_row(p.y);
    if (col < 1 || row < 1 || col > w - 2 || row > h - 2 || (col < 200 && row < 30)) continue;
    ++road_tested;
    road_hits += colour_near(img, col, row, road);
  }
  EXPECT_GE(road_tested, 4);
  EXPECT_EQ(road_hits, road_tested);
  // The bridge marker at the crossing, and a lake fill at the lake's centre.
  EXPECT_TRUE(
      colour_near(img, frame.to_col(job_->crossing.x), frame.to_row(job_->crossing.y), kBridgeColour, 8));
  const Rgb lake_centre =
      img.get(static_cast<int>(frame.to_col(500910)), static_cast<int>(frame.to_row(5000505)));
  EXPECT_GT(lake_centre.b, lake_centre.r + 40)
      << int(lake_centre.r) << "," << int(lake_centre.g) << "," << int(lake_centre.b);

  // The terrain only: no network colour at those places.
  req.style.networks = req.style.bridges = false;
  const RgbImage bare = render_store(job_->store, req);
  int bare_hits = 0;
  for (const Vec2& p : job_->river)
    bare_hits += colour_near(bare, frame.to_col(p.x), frame.to_row(p.y), water, 0);
  EXPECT_EQ(bare_hits, 0);
}

TEST_F(QaRender, DeterministicAndComparable) {
  RenderRequest req;
  req.levels = {3};
  req.width = 300;
  const fs::path a = dir_->path() / "a.png", b = dir_->path() / "b.png";
  write_png(render_store(job_->store, req), a);
  write_png(render_store(job_->store, req), b);
  EXPECT_EQ(file_bytes(a), file_bytes(b));
  EXPECT_FALSE(fs::exists(a.string() + ".aux.xml"));

  // Two levels side by side: the left panel is exactly the single render.
  const RgbImage single = render_store(job_->store, req);
  req.levels = {3, 0};
  const RgbImage pair = render_store(job_->store, req);
  EXPECT_EQ(pair.width(), 2 * 300 + 8);
  EXPECT_EQ(pair.height(), single.height());
  std::size_t differ_left = 0, differ_right = 0;
  for (int y = 0; y < single.height(); ++y)
    for (int x = 0; x < single.width(); ++x) {
      differ_left += !(pair.get(x, y) == single.get(x, y));
      differ_right += !(pair.get(x + 308, y) == single.get(x, y));
    }
  EXPECT_EQ(differ_left, 0u);
  EXPECT_GT(differ_right, 1000u);  // the coarse level looks different

  // The wireframe darkens the triangle edges; an area of interest zooms in.
  RenderRequest wire;
  wire.levels = {0};
  wire.width = 300;
  wire.aoi = Box2{test::kX0 + 700, test::kY0 + 350, test::kX0 + 1100, test::kY0 + 600};
  const RgbImage plain_img = render_store(job_->store, wire);
  wire.style.wireframe = true;
  const RgbImage wired = render_store(job_->store, wire);
  EXPECT_EQ(wired.width(), 300);
  EXPECT_EQ(wired.height(), 188);  // 300 * 250 / 400
  std::size_t darker = 0;
  for (int y = 0; y < wired.height(); ++y)
    for (int x = 0; x < wired.width(); ++x) {
      const Rgb p = plain_img.get(x, y), q = wired.get(x, y);
      darker += (q.r + q.g + q.b) + 30 < (p.r + p.g + p.b);
    }
  EXPECT_GT(darker, 300u);
}

TEST_F(QaRender, BadRequestsAreConfigErrors) {
  RenderRequest req;
  req.levels = {9};
  EXPECT_THROW(render_store(job_->store, req), ConfigError);
  req.levels = {};
  EXPECT_THROW(render_store(job_->store, req), ConfigError);
  req.levels = {0};
  req.aoi = Box2{1, 1, 1, 2};
  EXPECT_THROW(render_store(job_->store, req), ConfigError);
  EXPECT_THROW(render_store(dir_->path() / "nope", req), RuntimeError);
}

TEST(QaImage, TextLinesAndHistogram) {
  RgbImage img(60, 20);
  const int w = img.draw_text(1, 1, "L4 E=0.5", {0, 0, 0});
  EXPECT_EQ(w, RgbImage::text_width("L4 E=0.5"));
  std::size_t ink = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 60; ++x) ink += img.get(x, y) == Rgb{0, 0, 0};
  EXPECT_GT(ink, 40u);
  img.draw_line(0.5, 19.5, 59.5, 19.5, {255, 0, 0}, 1);
  for (int x = 0; x < 60; ++x) EXPECT_EQ(img.get(x, 19), (Rgb{255, 0, 0}));
  img.draw_line(-1e9, 5, 1e9, 5, {0, 255, 0}, 1);  // far outside: clamped, still drawn across
  EXPECT_EQ(img.get(30, 5), (Rgb{0, 255, 0}));

  QaHistogram h;
  h.lo = -1;
  h.hi = 1;
  h.counts.assign(10, 0);
  for (double e : {-0.95, 0.0, 0.05, 0.5, 0.99, 1.5}) h.add(e);
  EXPECT_EQ(h.counts[0], 1u);
  EXPECT_EQ(h.counts[5], 2u);
  EXPECT_EQ(h.counts[9], 1u);
  EXPECT_EQ(h.above, 1u);
  const RgbImage hist = draw_histogram(h, "LEVEL 0", 200, 100);
  EXPECT_EQ(hist.width(), 200);
  const auto [sd, fg] = pixel_stats(hist);
  EXPECT_GT(fg, 0.01);
}

}  // namespace
}  // namespace tnm
