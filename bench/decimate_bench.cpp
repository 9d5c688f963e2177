// decimate_bench: level building (build_levels) on regular grids, with the certified
// error re-measured by brute force (measure_vertical_error).
//
//   decimate_bench fractal [N=2048] [spacing=10] [relief=300]   levels 1, 5, 20 m
//   decimate_bench lake [N=1000]     a flat circular lake (staircase ring, a constrained
//                                    link) over about half of an N x N fractal grid
//   decimate_bench dem [PATH=../shared/data/jacksboro_dem.tif]   1, 5, 20 m, alone and chained
//
// A geographic DEM is put on a local metric grid of its posts (equirectangular metres
// at the centre latitude), two triangles per cell.
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "core/huge_pages.hpp"
#include "core/timer.hpp"
#include "decimate/build_levels.hpp"
#include "model/checks.hpp"
#include "support/synthetic.hpp"

namespace {

using namespace tnm;

TNModel grid_model(int cols, int rows, double dx, double dy, const std::vector<double>& z) {
  TNModel m;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      std::uint8_t f = kPointTerrain;
      const bool bx = c == 0 || c == cols - 1, by = r == 0 || r == rows - 1;
      if (bx || by) f |= kPointBorder;
      if (bx && by) f |= kPointCorner;
      m.points.add({c * dx, r * dy, z[static_cast<std::size_t>(r) * cols + c]}, f);
    }
  m.levels.emplace_back();
  Mesh& mesh = m.levels[0].mesh;
  mesh.reserve_triangles(2 * static_cast<std::size_t>(cols - 1) * (rows - 1));
  auto id = [&](int c, int r) { return static_cast<VertexId>(r * cols + c); };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const VertexId a = id(c, r), b = id(c + 1, r), d = id(c, r + 1), e = id(c + 1, r + 1);
      if ((c + r) % 2 == 0) {
        mesh.add_triangle(a, b, e);
        mesh.add_triangle(a, e, d);
      } else {
        mesh.add_triangle(a, b, d);
        mesh.add_triangle(b, e, d);
      }
    }
  mesh.build_twins();
  m.lattice.cols = cols;
  m.lattice.rows = rows;
  m.lattice.vertex.resize(static_cast<std::size_t>(cols) * rows);
  for (std::size_t i = 0; i < m.lattice.vertex.size(); ++i) m.lattice.vertex[i] = static_cast<VertexId>(i);
  return m;
}

// A lake over the cells whose centres are within 0.4 N of the middle: posts of those
// cells flattened to their lowest height, the outline (grid edges, a staircase) one
// closed constrained link with one node.
void add_lake(TNModel& m, int n) {
  const double c0 = (n - 1) / 2.0, radius = 0.4 * n;
  auto inside = [&](int c, int r) {
    return c >= 0 && r >= 0 && c < n - 1 && r < n - 1 && std::hypot(c + 0.5 - c0, r + 0.5 - c0) <= radius;
  };
  auto id = [&](int c, int r) { return static_cast<VertexId>(r * n + c); };
  std::map<VertexId, VertexId> next;  // boundary edges, lake on the left
  double level = 1e300;
  std::vector<VertexId> lake;
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      if (!inside(c, r)) continue;
      for (VertexId v : {id(c, r), id(c + 1, r), id(c, r + 1), id(c + 1, r + 1)}) {
        level = std::min(level, m.points[v].z);
        lake.push_back(v);
      }
      if (!inside(c, r - 1)) next[id(c, r)] = id(c + 1, r);
      if (!inside(c + 1, r)) next[id(c + 1, r)] = id(c + 1, r + 1);
      if (!inside(c, r + 1)) next[id(c + 1, r + 1)] = id(c, r + 1);
      if (!inside(c - 1, r)) next[id(c, r + 1)] = id(c, r);
    }
  for (VertexId v : lake) m.points[v].z = level;
  std::vector<VertexId> ring{next.begin()->first};
  do ring.push_back(next.at(ring.back()));
  while (ring.back() != ring.front());
  CurveNetwork net;
  net.name = "lakes";
  net.cls = NetworkClass::lake;
  net.nodes.push_back({0, ring.front(), NodeKind::end, false, 0});
  net.links.push_back({0, 0, 0, 0, 0, {}});
  m.networks.push_back(net);
  m.points.add_flags(ring.front(), kPointNode);
  m.levels[0].chains.resize(1);
  m.levels[0].chains[0].add_chain(ring);
  Mesh& mesh = m.levels[0].mesh;
  for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h) {
    const VertexId a = mesh.origin(h), b = mesh.dest(h);
    const auto fa = next.find(a), fb = next.find(b);
    if ((fa != next.end() && fa->second == b) || (fb != next.end() && fb->second == a))
      mesh.add_flags(h, kEdgeConstrained | kEdgeLake);
  }
  std::printf("lake: %zu ring vertices, %zu lake posts at %.2f m\n", ring.size() - 1, lake.size() / 4, level);
}

void run(const TNModel& base, const std::vector<double>& tolerances, bool verify) {
  TNModel m = base;
  const auto pts = m.points.points();
  const std::vector<Vec3> samples(pts.begin(), pts.end());
  LevelsSection levels;
  levels.tolerances = tolerances;
  Timer t;
  const auto stats = build_levels(m, levels);
  const double total = t.seconds();
  std::printf("  levels");
  for (double e : tolerances) std::printf(" %g", e);
  std::printf(" m: %.2f s total, peak RSS %.0f MB\n", total, peak_rss_bytes() / 1e6);
  for (std::size_t k = stats.size(); k-- > 0;) {
    const Level& lv = m.levels[k];
    std::printf("    eps %6g: %9zu vertices %9zu triangles %9zu collapses %7.2f s  bookkept max %.4f",
                stats[k].tolerance, stats[k].vertices, stats[k].triangles, stats[k].collapses,
                stats[k].seconds, lv.max_error);
    if (verify) {
      const VerticalError err = measure_vertical_error(lv.mesh, m.points, samples);
      std::printf("  measured max %.4f rmse %.4f outside %zu", err.max, err.rmse, err.outside);
    }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  tnm::reexec_with_huge_pages(argv, tnm::HeapUse::many_sizes);  // as tnm does, but for cases of many sizes
  const std::string mode = argc > 1 ? argv[1] : "fractal";
  if (mode == "fractal") {
    const int n = argc > 2 ? std::atoi(argv[2]) : 2048;
    const double spacing = argc > 3 ? std::atof(argv[3]) : 10;
    const double relief = argc > 4 ? std::atof(argv[4]) : 300;
    const test::Grid g = test::fractal_grid(n, n, spacing, 1, relief);
    const TNModel m = grid_model(n, n, spacing, spacing, g.z);
    std::printf("fractal %dx%d, %.0f m spacing, relief %.0f m: %zu vertices, %zu triangles\n", n, n, spacing,
                relief, m.points.size(), m.levels[0].mesh.num_triangles());
    run(m, {1, 5, 20}, n <= 1024);
    return 0;
  }
  if (mode == "lake") {
    const int n = argc > 2 ? std::atoi(argv[2]) : 1000;
    const test::Grid g = test::fractal_grid(n, n, 10, 1000, 300);
    TNModel m = grid_model(n, n, 10, 10, g.z);
    add_lake(m, n);
    std::printf("lake %dx%d, 10 m spacing: %zu vertices\n", n, n, m.points.size());
    run(m, {1, 5, 20}, n <= 1024);
    return 0;
  }
  const std::string path = argc > 2 ? argv[2] : std::string(TNM_SHARED_DATA) + "/jacksboro_dem.tif";
  GDALAllRegister();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!ds) {
    std::fprintf(stderr, "cannot open %s\n", path.c_str());
    return 3;
  }
  const int cols = ds->GetRasterXSize(), rows = ds->GetRasterYSize();
  double gt[6];
  ds->GetGeoTransform(gt);
  std::vector<double> raster(static_cast<std::size_t>(cols) * rows);
  if (ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, cols, rows, raster.data(), cols, rows, GDT_Float64, 0,
                                     0) != CE_None)
    return 3;
  const bool geographic = ds->GetSpatialRef() && ds->GetSpatialRef()->IsGeographic();
  GDALClose(ds);
  double dx = std::abs(gt[1]), dy = std::abs(gt[5]);
  if (geographic) {
    const double lat0 = (gt[3] + gt[5] * rows / 2) * M_PI / 180, r = 6371008.8;
    dx = r * std::cos(lat0) * dx * M_PI / 180;
    dy = r * dy * M_PI / 180;
  }
  // Row 0 of the raster is north; grid row 0 is south.
  std::vector<double> z(raster.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      z[static_cast<std::size_t>(r) * cols + c] = raster[static_cast<std::size_t>(rows - 1 - r) * cols + c];
  const TNModel m = grid_model(cols, rows, dx, dy, z);
  std::printf("%s: %dx%d posts, %.1f m x %.1f m, %zu triangles\n", path.c_str(), cols, rows, dx, dy,
              m.levels[0].mesh.num_triangles());
  for (double e : {1.0, 5.0, 20.0}) run(m, {e}, true);
  run(m, {1, 5, 20}, true);
  return 0;
}
