#include "qa_fixtures.hpp"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "config/load_config.hpp"
#include "core/checksum.hpp"
#include "partition/tile_key.hpp"
#include "pipeline/job_plan.hpp"
#include "pipeline/tiled_job.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"
#include "unit/io/gdal_fixtures.hpp"

namespace tnm::test {
namespace fs = std::filesystem;
namespace {

constexpr int kCols = 121, kRows = 61;
constexpr double kSpacing = 10;

double valley_y(double x) { return 300 + 80 * std::sin((x - kX0) / 300.0); }  // metres above kY0

double height(double x, double y) {
  const double xr = x - kX0, yr = y - kY0;
  return 200 - 0.04 * xr + 0.08 * std::abs(yr - valley_y(x)) + 2 * std::sin(xr / 37.0) * std::cos(yr / 53.0);
}

std::string wkt_line(const std::vector<Vec2>& pts) {
  std::string s = "LINESTRING (";
  for (std::size_t i = 0; i < pts.size(); ++i)
    s += fmt::format("{}{:.3f} {:.3f}", i ? ", " : "", pts[i].x, pts[i].y);
  return s + ")";
}

}  // namespace

QaTempDir::QaTempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() / fmt::format("tnm_qa_{}_{}_{}", tag, ::getpid(), counter++);
  fs::remove_all(path_);
  fs::create_directories(path_);
}

QaTempDir::~QaTempDir() {
  if (std::getenv("TNM_KEEP_TEST_DIRS")) return;  // to look at the reports and pictures
  std::error_code ec;
  fs::remove_all(path_, ec);
}

SyntheticJob build_synthetic_job(const fs::path& dir, bool bridge_rule) {
  SyntheticJob job;
  const std::string wkt = epsg_wkt(32633);
  std::vector<double> z;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c) {
      // Row 0 is north; posts at cell centres.
      const double x = kX0 + (c + 0.5) * kSpacing, y = kY0 + (kRows - r - 0.5) * kSpacing;
      z.push_back(height(x, y));
    }
  const double gt[6] = {kX0, kSpacing, 0, kY0 + kRows * kSpacing, 0, -kSpacing};
  write_geotiff((dir / "dem.tif").string(), kCols, kRows, z, gt, wkt);

  for (double x = kX0 + 20; x <= kX0 + 1190; x += 90) job.river.push_back({x, kY0 + valley_y(x)});
  for (int i = 0; i <= 6; ++i) {
    const double t = i / 6.0;
    job.road.push_back({kX0 + 300 + 90 * t + 12 * std::sin(6 * t), kY0 + 60 + 480 * t});
  }
  job.lake = {{kX0 + 840, kY0 + 460},
              {kX0 + 970, kY0 + 455},
              {kX0 + 980, kY0 + 540},
              {kX0 + 850, kY0 + 550},
              {kX0 + 840, kY0 + 460}};
  // The crossing of the road with the river (both polylines, first intersection).
  for (std::size_t i = 0; i + 1 < job.road.size(); ++i)
    for (std::size_t j = 0; j + 1 < job.river.size(); ++j) {
      const Vec2 p = job.road[i], q = job.road[i + 1], u = job.river[j], v = job.river[j + 1];
      const double d = (q.x - p.x) * (v.y - u.y) - (q.y - p.y) * (v.x - u.x);
      if (d == 0) continue;
      const double t = ((u.x - p.x) * (v.y - u.y) - (u.y - p.y) * (v.x - u.x)) / d;
      const double s = ((u.x - p.x) * (q.y - p.y) - (u.y - p.y) * (q.x - p.x)) / d;
      if (t >= 0 && t <= 1 && s >= 0 && s <= 1) job.crossing = {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
    }
  std::string ring = "POLYGON ((";
  for (std::size_t i = 0; i < job.lake.size(); ++i)
    ring += fmt::format("{}{:.3f} {:.3f}", i ? ", " : "", job.lake[i].x, job.lake[i].y);
  ring += "))";
  const std::string gpkg = (dir / "nets.gpkg").string();
  write_layer(gpkg, "rivers", wkt, wkbLineString, {{"name"}}, {{wkt_line(job.river), {"Test River"}}});
  write_layer(gpkg, "lakes", wkt, wkbPolygon, {{"name"}}, {{ring, {"Test Lake"}}});
  write_layer(gpkg, "roads", wkt, wkbLineString, {{"ref"}}, {{wkt_line(job.road), {"B1"}}});

  job.store = dir / "store";
  std::ofstream(dir / "job.yaml") << fmt::format(R"(job: {{name: qa-synthetic, output: store, threads: 1}}
crs: auto
terrain: [{{path: dem.tif}}]
networks:
  - {{name: rivers, path: nets.gpkg, layer: rivers, class: river, z: sample}}
  - {{name: lakes, path: nets.gpkg, layer: lakes, class: lake, z: sample}}
  - {{name: roads, path: nets.gpkg, layer: roads, class: road, z: sample}}
tiling: {{tile_size: 610, halo: 40}}
levels: {{tolerances: [0.5, 2, 5]}}
rules: {{snap: 0.5, rivers: {{monotone: fix, flow: auto}}, bridges: {}}}
)",
                                                 bridge_rule ? "[[road, river]]" : "[]");
  const JobConfig cfg = load_config(dir / "job.yaml");
  const JobPlan plan = make_plan(cfg, 1);
  TiledOptions opt;
  opt.threads = 1;
  run_tiled_job(cfg, plan, opt);
  return job;
}

void rewrite_tile(const fs::path& store, const std::string& name, const std::function<void(TNModel&)>& edit) {
  Manifest m = read_manifest(store);
  for (ManifestTile& t : m.tiles) {
    if (TileKey{t.col, t.row}.name() != name) continue;
    TNModel model = read_tile(store / t.file);
    edit(model);
    const std::string bytes = encode_tile(model);
    write_file_atomic(store / t.file, bytes);
    t.crc32 = crc32(bytes.data(), bytes.size());
    t.bytes = bytes.size();
    write_manifest(store, m);
    return;
  }
  throw std::runtime_error("rewrite_tile: no tile " + name);
}

}  // namespace tnm::test
