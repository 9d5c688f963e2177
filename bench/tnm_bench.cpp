// tnm_bench: the whole single-tile pipeline stage by stage (issue 8), with a CGAL-only
// baseline on the same inputs in the same process. Prints one Markdown table and a
// one-line summary. Driven by bench/run.sh.
//
//   tnm_bench [--quick] [--sizes 1,4,16] [--cgal-max-cells N] [--work DIR] [--tiled TEXT]
//   tnm_bench --gen-tiled DIR CELLS [K] [--seed N]  writes a synthetic DEM + networks + a config
//                                        of K x K tiles (K = 3; seed 4242, the bench's)
//
// Synthetic inputs are a pure function of the seed: a fractal DEM (tests/support) at 10 m
// in EPSG:32633, written as GeoTIFF and read back through io/, rivers that follow the
// terrain downhill (steepest descent on the posts), one lake, roads crossing both.
// Peak RSS per stage: VmHWM after resetting it ("5" > /proc/self/clear_refs).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <gdal_priv.h>
#include <malloc.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "config/load_config.hpp"
#include "construct/build_finest_level.hpp"
#include "core/error.hpp"
#include "core/huge_pages.hpp"
#include "core/timer.hpp"
#include "decimate/build_levels.hpp"
#include "export/exporters.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "model/checks.hpp"
#include "pipeline/run_job.hpp"
#include "store/tile_file.hpp"
#include "support/synthetic.hpp"

namespace fs = std::filesystem;
using namespace tnm;

namespace {

// ---------------------------------------------------------------- memory
void reset_peak() {
  malloc_trim(0);  // give freed heap back so the next stage's peak is its own
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}
double status_mb(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + std::strlen(key)) / 1024.0;
  return 0;
}
double vmhwm_mb() { return status_mb("VmHWM:"); }

// ---------------------------------------------------------------- construct sub-laps
// build_finest_level logs "construct: <what> <s> s (<cpu> s cpu)" at debug level; a sink
// collects them so hydro rules can be reported apart without touching construct/.
class LapSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::vector<std::pair<std::string, double>> laps;

 protected:
  void sink_it_(const spdlog::details::log_msg& m) override {
    const std::string s(m.payload.data(), m.payload.size());
    if (m.level >= spdlog::level::warn) std::fprintf(stderr, "[%s] %s\n", m.level == spdlog::level::warn ? "warn" : "error", s.c_str());
    if (s.rfind("construct: ", 0) != 0) return;
    const auto p = s.find(" s (");
    if (p == std::string::npos) return;
    const auto q = s.rfind(' ', p - 1);
    if (q == std::string::npos || q < 11) return;
    laps.emplace_back(s.substr(11, q - 11), std::atof(s.c_str() + q + 1));
  }
  void flush_() override {}
};
std::shared_ptr<LapSink> g_laps;

// ---------------------------------------------------------------- synthetic inputs
struct Synthetic {
  test::Grid grid;
  std::vector<std::vector<Vec2>> rivers, roads;
  std::vector<std::vector<Vec2>> lakes;  // open rings (GeoJSON closes them)
};

// Post paths of steepest descent (8 neighbours) over a cols x rows grid of heights, from
// the highest of 16 random posts each: a path ends at a pit, at the grid's edge, or on a
// post of an earlier path (a junction); paths shorter than 12 posts are dropped.
template <class Height>
std::vector<std::vector<std::pair<int, int>>> steepest_paths(int cols, int rows, Height at, test::Rng& rng,
                                                             int count) {
  std::vector<std::vector<std::pair<int, int>>> out;
  std::vector<int> owner(static_cast<std::size_t>(cols) * rows, -1);
  const auto own = [&](int c, int r) -> int& { return owner[static_cast<std::size_t>(r) * cols + c]; };
  for (int k = 0; k < count; ++k) {
    int bc = 0, br = 0;
    double bz = -1e300;
    for (int t = 0; t < 16; ++t) {
      const int c = 2 + static_cast<int>(rng.uniform() * (cols - 4)),
                r = 2 + static_cast<int>(rng.uniform() * (rows - 4));
      if (at(c, r) > bz && own(c, r) < 0) bz = at(c, r), bc = c, br = r;
    }
    std::vector<std::pair<int, int>> path{{bc, br}};
    int c = bc, r = br;
    bool joined = false;
    while (true) {
      int nc = c, nr = r;
      double nz = at(c, r);
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int cc = c + dc, rr = r + dr;
          if ((dc || dr) && cc >= 0 && rr >= 0 && cc < cols && rr < rows && at(cc, rr) < nz)
            nz = at(cc, rr), nc = cc, nr = rr;
        }
      if (nc == c && nr == r) break;
      // Diagonal steps must not cross an earlier river's diagonal through the same square.
      if (nc != c && nr != r) {
        const int o1 = own(nc, r), o2 = own(c, nr);
        if (o1 >= 0 && o1 == o2) break;
      }
      c = nc, r = nr;
      path.push_back({c, r});
      if (own(c, r) >= 0) {
        joined = true;
        break;
      }
      if (c == 0 || r == 0 || c == cols - 1 || r == rows - 1) break;
    }
    if (path.size() < 12) continue;
    for (std::size_t i = 0; i + (joined ? 1 : 0) < path.size(); ++i) own(path[i].first, path[i].second) = k;
    out.push_back(std::move(path));
  }
  return out;
}

Synthetic make_synthetic(int side, std::uint32_t seed, bool flat_lake_only) {
  Synthetic s;
  const double sp = 10;
  s.grid = test::fractal_grid(side, side, sp, seed, 300.0);
  s.grid.x0 = 500000;
  s.grid.y0 = 5000000;
  const test::Grid& g = s.grid;
  const double L = (side - 1) * sp;
  auto P = [&](double fx, double fy) { return Vec2{g.x0 + fx * L, g.y0 + fy * L}; };
  test::Rng rng(seed * 7919ull + 1);
  auto ring = [&](Vec2 c, double r, int n) {
    std::vector<Vec2> pts;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n, rr = r * (1 + 0.08 * std::sin(5 * a + 1.3));
      pts.push_back({c.x + rr * std::cos(a), c.y + rr * std::sin(a)});
    }
    return pts;
  };
  if (flat_lake_only) {  // one lake over ~half the domain: a flat 1M-cell case
    s.lakes.push_back(ring(P(0.5, 0.5), 0.4 * L, 256));
    return s;
  }
  // Roads: 3 west-east and 2 south-north wiggly lines, a vertex every 50 m.
  auto road = [&](bool we, double f) {
    std::vector<Vec2> pts;
    const int n = std::max(8, static_cast<int>(L / 50));
    for (int i = 0; i <= n; ++i) {
      const double t = 0.001 + 0.998 * i / n, w = f + 0.02 * std::sin(t * 9 + f * 17);
      pts.push_back(we ? P(t, w) : P(w, t));
    }
    return pts;
  };
  for (double f : {0.2, 0.45, 0.85}) s.roads.push_back(road(true, f));
  for (double f : {0.3, 0.7}) s.roads.push_back(road(false, f));
  // Lake between the roads (centre (0.5, 0.65), clear of every road's wiggle).
  s.lakes.push_back(ring(P(0.5, 0.65), 0.07 * L, 64));
  // Rivers: steepest descent over the posts from high starting posts.
  for (const auto& path : steepest_paths(
           side, side, [&](int c, int r) { return g.at(c, r); }, rng, std::max(4, side / 40))) {
    std::vector<Vec2> line;
    for (auto [pc, pr] : path) line.push_back({g.x0 + pc * sp, g.y0 + pr * sp});
    s.rivers.push_back(std::move(line));
  }
  return s;
}

void write_geotiff(const test::Grid& g, const std::string& wkt, const fs::path& path) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  char** opts = nullptr;
  opts = CSLSetNameValue(opts, "TILED", "YES");
  GDALDataset* ds = drv->Create(path.c_str(), g.cols, g.rows, 1, GDT_Float32, opts);
  CSLDestroy(opts);
  if (!ds) throw RuntimeError("cannot create " + path.string());
  double gt[6] = {g.x0 - g.spacing / 2, g.spacing, 0, g.y0 + (g.rows - 1) * g.spacing + g.spacing / 2, 0, -g.spacing};
  ds->SetGeoTransform(gt);
  ds->SetProjection(wkt.c_str());
  std::vector<float> row(g.cols);
  for (int r = 0; r < g.rows; ++r) {  // raster row 0 = north = grid row rows-1
    for (int c = 0; c < g.cols; ++c) row[c] = static_cast<float>(g.at(c, g.rows - 1 - r));
    if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, r, g.cols, 1, row.data(), g.cols, 1, GDT_Float32, 0, 0) != CE_None)
      throw RuntimeError("cannot write " + path.string());
  }
  GDALClose(ds);
}

// crs_urn empty: no crs member (RFC 7946: longitude, latitude on WGS 84).
void write_geojson(const std::vector<std::vector<Vec2>>& lines, bool polygons, const fs::path& path,
                   const std::string& crs_urn = "urn:ogc:def:crs:EPSG::32633") {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw RuntimeError("cannot create " + path.string());
  std::fprintf(f, "{\"type\":\"FeatureCollection\",");
  if (!crs_urn.empty())
    std::fprintf(f, "\"crs\":{\"type\":\"name\",\"properties\":{\"name\":\"%s\"}},", crs_urn.c_str());
  std::fprintf(f, "\"features\":[\n");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::fprintf(f, "%s{\"type\":\"Feature\",\"id\":%zu,\"properties\":{\"name\":\"f%zu\"},\"geometry\":{\"type\":\"%s\",\"coordinates\":%s",
                 i ? ",\n" : "", i + 1, i + 1, polygons ? "Polygon" : "LineString", polygons ? "[[" : "[");
    std::vector<Vec2> pts = lines[i];
    if (polygons) pts.push_back(pts.front());
    const char* xy = crs_urn.empty() ? "%s[%.9f,%.9f]" : "%s[%.3f,%.3f]";  // degrees or metres
    for (std::size_t j = 0; j < pts.size(); ++j) std::fprintf(f, xy, j ? "," : "", pts[j].x, pts[j].y);
    std::fprintf(f, "%s}}", polygons ? "]]" : "]");
  }
  std::fprintf(f, "\n]}\n");
  std::fclose(f);
}

// Writes the synthetic case's files and returns a config for it (levels 1, 5, 20 m).
JobConfig write_synthetic(const Synthetic& s, const fs::path& dir, const std::string& name) {
  fs::create_directories(dir);
  const std::string wkt = resolve_crs("EPSG:32633", "crs");
  write_geotiff(s.grid, wkt, dir / "dem.tif");
  JobConfig cfg;
  cfg.file = dir / "job.yaml";
  cfg.job.name = name;
  cfg.job.output = dir / "out";
  cfg.crs = "EPSG:32633";
  TerrainInput t;
  t.path = dir / "dem.tif";
  cfg.terrain.push_back(t);
  auto net = [&](const std::string& n, NetworkClass cls, const std::vector<std::vector<Vec2>>& lines, bool poly) {
    if (lines.empty()) return;
    write_geojson(lines, poly, dir / (n + ".geojson"));
    NetworkInput in;
    in.name = n;
    in.path = dir / (n + ".geojson");
    in.cls = cls;
    in.z = ZSource::sample;
    cfg.networks.push_back(in);
  };
  net("rivers", NetworkClass::river, s.rivers, false);
  net("lakes", NetworkClass::lake, s.lakes, true);
  net("roads", NetworkClass::road, s.roads, false);
  if (!s.rivers.empty() && !s.roads.empty()) cfg.rules.bridges.push_back({NetworkClass::road, NetworkClass::river});
  cfg.levels.tolerances = {1, 5, 20};
  return cfg;
}

// Rivers and lakes over a real DEM in geographic degrees (WGS 84, as jacksboro_dem.tif),
// for the quality bar "within 1.10 of its own network-free count once the rivers and
// lakes are forced in": rivers of steepest descent over the posts (as the synthetic
// ones), and a lake (a ring of 4 posts' radius) around each pit a river ends in, away
// from the edge and from other lakes. Returns the network inputs (GeoJSON in dir).
std::vector<NetworkInput> dem_rivers_and_lakes(const fs::path& dem, const fs::path& dir) {
  GDALDataset* ds = GDALDataset::Open(dem.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY);
  if (!ds) throw RuntimeError("cannot open " + dem.string());
  const int cols = ds->GetRasterXSize(), rows = ds->GetRasterYSize();
  double gt[6];
  std::vector<double> z(static_cast<std::size_t>(cols) * rows);
  const bool ok = ds->GetGeoTransform(gt) == CE_None &&
                  ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, cols, rows, z.data(), cols, rows, GDT_Float64,
                                                 0, 0) == CE_None;
  GDALClose(ds);
  if (!ok) throw RuntimeError("cannot read " + dem.string());
  const auto at = [&](int c, int r) { return z[static_cast<std::size_t>(r) * cols + c]; };
  const auto pos = [&](double c, double r) {
    return Vec2{gt[0] + (c + 0.5) * gt[1], gt[3] + (r + 0.5) * gt[5]};
  };
  test::Rng rng(4242);
  std::vector<std::vector<Vec2>> rivers, lakes;
  std::vector<std::pair<int, int>> centres;
  constexpr double kLakeRadius = 4;  // posts
  for (const auto& path : steepest_paths(cols, rows, at, rng, std::max(4, std::max(cols, rows) / 40))) {
    std::vector<Vec2> line;
    for (auto [c, r] : path) line.push_back(pos(c, r));
    rivers.push_back(std::move(line));
    const auto [c, r] = path.back();
    const bool pit = c > 8 && r > 8 && c < cols - 9 && r < rows - 9;
    bool apart = true;
    for (auto [lc, lr] : centres) apart = apart && std::hypot(c - lc, r - lr) > 4 * kLakeRadius;
    if (!pit || !apart) continue;
    centres.push_back({c, r});
    std::vector<Vec2> ring;
    for (int i = 0; i < 24; ++i) {
      const double a = 2 * M_PI * i / 24;
      ring.push_back(pos(c + kLakeRadius * std::cos(a), r + kLakeRadius * std::sin(a)));
    }
    lakes.push_back(std::move(ring));
  }
  fs::create_directories(dir);
  std::vector<NetworkInput> out;
  const auto net = [&](const std::string& n, NetworkClass cls, const std::vector<std::vector<Vec2>>& lines,
                       bool poly) {
    if (lines.empty()) return;
    write_geojson(lines, poly, dir / (n + ".geojson"), "");
    NetworkInput in;
    in.name = n;
    in.path = dir / (n + ".geojson");
    in.cls = cls;
    in.z = ZSource::sample;
    out.push_back(in);
  };
  net("rivers", NetworkClass::river, rivers, false);
  net("lakes", NetworkClass::lake, lakes, true);
  return out;
}

// ---------------------------------------------------------------- CGAL baseline
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using CDTP = CGAL::Constrained_triangulation_plus_2<CDT>;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

double cgal_construct(const std::vector<Vec3>& pts, const std::vector<NetworkData>& nets, std::size_t* faces) {
  std::vector<K::Point_2> p2;
  p2.reserve(pts.size());
  for (const Vec3& p : pts) p2.emplace_back(p.x, p.y);
  Timer t;
  CDTP cdt;
  cdt.insert(p2.begin(), p2.end());
  for (const NetworkData& n : nets)
    for (const Feature& f : n.layer.features)
      for (const FeaturePart& part : f.parts) {
        std::vector<K::Point_2> c;
        for (const Vec3& q : part.points) c.emplace_back(q.x, q.y);
        if (c.size() >= 2) cdt.insert_constraint(c.begin(), c.end(), part.closed);
      }
  const double s = t.seconds();
  *faces = cdt.number_of_faces();
  return s;
}

struct CgalLevel {
  double seconds = 0;
  std::size_t vertices = 0, triangles = 0;
  VerticalError err;
};

std::size_t edge_count(const Mesh& m) {
  std::size_t interior = 0, boundary = 0;
  for (HalfEdgeId h = 0; h < m.num_half_edges(); ++h) (m.is_boundary(h) ? boundary : interior)++;
  return boundary + interior / 2;
}

// Surface_mesh of the finest level; network edges (and the domain boundary, so the
// surface keeps covering the samples) constrained; Lindstrom-Turk cost and placement,
// constrained placement; collapsed step by step to each tnm level's edge count.
std::vector<CgalLevel> cgal_simplify(const TNModel& model, const std::vector<Vec3>& samples) {
  const Mesh& fine = model.finest().mesh;
  SM sm;
  const std::size_t nv = fine.vertex_bound();
  std::vector<SM::Vertex_index> vi(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = model.points[static_cast<VertexId>(v)];
    vi[v] = sm.add_vertex(K::Point_3(p.x, p.y, p.z));
  }
  for (TriangleId t = 0; t < fine.num_triangles(); ++t)
    sm.add_face(vi[fine.vertex(t, 0)], vi[fine.vertex(t, 1)], vi[fine.vertex(t, 2)]);
  auto ecm = sm.add_property_map<SM::Edge_index, bool>("e:constrained", false).first;
  for (HalfEdgeId h = 0; h < fine.num_half_edges(); ++h)
    if (fine.is_constrained(h) || fine.is_boundary(h)) {
      const auto he = sm.halfedge(vi[fine.origin(h)], vi[fine.dest(h)]);
      if (he != SM::null_halfedge()) ecm[sm.edge(he)] = true;
    }
  std::vector<CgalLevel> out(model.levels.size() - 1);
  for (std::size_t k = model.levels.size() - 1; k-- > 0;) {
    const std::size_t target = edge_count(model.levels[k].mesh);
    SMS::Count_stop_predicate<SM> stop(target);
    SMS::Constrained_placement<SMS::LindstromTurk_placement<SM>, decltype(ecm)> placement(ecm);
    Timer t;
    SMS::edge_collapse(sm, stop, CGAL::parameters::edge_is_constrained_map(ecm).get_cost(SMS::LindstromTurk_cost<SM>()).get_placement(placement));
    out[k].seconds = t.seconds();
    // To a tnm Mesh for the same error measurement as tnm's levels.
    PointStore ps;
    std::vector<VertexId> id(sm.number_of_vertices() + sm.number_of_removed_vertices(), kNone);
    for (auto v : sm.vertices()) {
      const auto& p = sm.point(v);
      id[v.idx()] = ps.add({p.x(), p.y(), p.z()}, kPointTerrain);
    }
    Mesh m;
    for (auto f : sm.faces()) {
      VertexId tri[3];
      int i = 0;
      for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) tri[i++] = id[v.idx()];
      m.add_triangle(tri[0], tri[1], tri[2]);
    }
    out[k].vertices = sm.number_of_vertices();
    out[k].triangles = sm.number_of_faces();
    out[k].err = measure_vertical_error(m, ps, samples);
  }
  return out;
}

// ---------------------------------------------------------------- one case
struct Row {
  std::string cs, stage;
  double s = NAN, cells_s = NAN;
  std::string vertices, triangles, err, rss, ratio_t, ratio_e, note;
};
std::vector<Row> g_rows;
std::vector<std::string> g_summary;

std::string fmtd(const char* f, double v) {
  if (std::isnan(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

struct CaseResult {
  double cells = 0, total_s = 0, peak_mb = 0;
  std::vector<std::size_t> triangles;  // coarse .. fine
};

CaseResult run_case(const std::string& name, const JobConfig& cfg, std::size_t cgal_max_cells, const fs::path& work,
                    const std::vector<std::size_t>& reference_triangles = {}) {
  CaseResult res;
  auto add = [&](Row r) {
    r.cs = name;
    g_rows.push_back(std::move(r));
  };
  const std::string wkt = working_crs(cfg, nullptr);
  const fs::path base = cfg.file.parent_path();
  double total = 0, peak = 0;
  auto stage_end = [&](const std::string& st, Timer& t, Row r = {}) {
    r.stage = st;
    r.s = t.seconds();
    const double mb = vmhwm_mb();
    r.rss = fmtd("%.0f", mb);
    peak = std::max(peak, mb);
    total += r.s;
    add(r);
    reset_peak();
    t.reset();
  };
  fprintf(stderr, "== %s\n", name.c_str());
  // Each case stands for a job of its own: the heap an earlier case freed goes back to
  // the system first, so it is not counted as this case's.
  ::malloc_trim(0);
  reset_peak();
  const double base_mb = status_mb("VmRSS:");  // process before the case (GDAL, PROJ, heap kept)
  Timer t;
  TerrainSamples terrain = read_terrain(cfg.terrain[0], base, wkt, cfg.rules.on_bad_sample);
  std::vector<NetworkData> nets;
  for (const auto& n : cfg.networks)
    nets.push_back({n, read_network(n, base, wkt, terrain.domain, cfg.rules.on_bad_feature, nullptr)});
  const double cells = terrain.grid_cols > 0 ? double(terrain.grid_cols) * terrain.grid_rows : double(terrain.points.size());
  res.cells = cells;
  std::size_t net_vertices = 0;
  for (const auto& n : nets)
    for (const auto& f : n.layer.features)
      for (const auto& p : f.parts) net_vertices += p.points.size();
  stage_end("read", t, {.note = fmtd("%.0f samples", double(terrain.points.size())) + ", " + std::to_string(net_vertices) + " network vertices"});

  g_laps->laps.clear();
  spdlog::set_level(spdlog::level::debug);
  TNModel model = build_finest_level(std::move(terrain), nets, cfg.rules, wkt);  // as build_tile does
  spdlog::set_level(spdlog::level::warn);
  terrain.points.clear();
  terrain.points.shrink_to_fit();
  terrain.post_index.clear();
  terrain.post_index.shrink_to_fit();
  const double construct_s = t.seconds();
  double hydro = 0, cdt_s = 0;
  for (auto& [what, s] : g_laps->laps) {
    if (what == "cdt") cdt_s += s;
    else if (what != "model") hydro += s;
  }
  const Mesh& fm = model.finest().mesh;
  stage_end("construct", t,
            {.vertices = std::to_string(fm.vertex_bound()), .triangles = std::to_string(fm.num_triangles()),
             .note = fmtd("cdt %.2f s", cdt_s) + ", " + std::to_string(model.report.crossings) + " crossings, " +
                     std::to_string(model.bridges.size()) + " bridges"});
  total -= hydro;  // counted in the hydro row below instead
  Row hr;
  hr.cs = name;
  hr.stage = "hydro rules";
  hr.s = hydro;
  hr.note = "part of construct: network heights, snap+lakes, topology+river profiles";
  g_rows.back().s = construct_s - hydro;
  g_rows.back().note += " (excl. hydro rules)";
  g_rows.push_back(hr);
  total += hydro;

  const auto stats = build_levels(model, cfg.levels);
  const double decimate_s = t.seconds();
  const double decimate_mb = vmhwm_mb();
  reset_peak();
  t.reset();
  peak = std::max(peak, decimate_mb);
  total += decimate_s;

  // tnm's own last stages first, as build_tile runs them: the exports and the tile
  // write (which frees the model). The CGAL baseline and the error check then read the
  // tile back, so that their memory (and the heap CGAL leaves) is not in tnm's peaks.
  const std::size_t rows_before_io = g_rows.size();
  const fs::path out = work / name;
  fs::create_directories(out);
  {
    t.reset();
    ExportOptions eo;
    eo.level = 0;
    export_ply(model, eo, out / "level0.ply");
    stage_end("export ply L0", t);
    export_gpkg(model, eo, out / "level0.gpkg");
    stage_end("export gpkg L0", t);
    write_tile(out / "0_0.tnt", std::move(model));  // streamed, as build_tile writes
    stage_end("write tile", t, {.note = fmtd("%.1f MB", fs::file_size(out / "0_0.tnt") / 1e6)});
  }
  const std::vector<Row> io_rows(g_rows.begin() + static_cast<std::ptrdiff_t>(rows_before_io), g_rows.end());
  g_rows.resize(rows_before_io);
  model = read_tile(out / "0_0.tnt");
  const std::vector<Vec3> samples(model.points.points().begin(), model.points.points().end());

  // CGAL baseline: construction from the same samples and network polylines; edge
  // collapse from the same finest mesh to each level's edge count.
  const bool with_cgal = cells <= double(cgal_max_cells);
  std::vector<CgalLevel> cg;
  double cgal_construct_s = NAN;
  std::size_t cgal_faces = 0;
  // The finest level is gone after build_levels (levels are nested prefixes, but the
  // finest mesh is levels.back()): still there.
  if (with_cgal) {
    fprintf(stderr, "   cgal simplify\n");
    cg = cgal_simplify(model, samples);
    TerrainSamples again = read_terrain(cfg.terrain[0], base, wkt, cfg.rules.on_bad_sample);
    cgal_construct_s = cgal_construct(again.points, nets, &cgal_faces);
  }
  reset_peak();
  // construct ratio on the construct row (tnm construct incl. hydro vs CGAL CDT only)
  for (auto& r : g_rows)
    if (r.cs == name && r.stage == "construct" && with_cgal)
      r.ratio_t = fmtd("%.2f", construct_s / cgal_construct_s) + " (incl. hydro; CGAL CDT_plus " + fmtd("%.2f s", cgal_construct_s) + ", " + std::to_string(cgal_faces) + " tri)";

  double tnm_dec_sum = 0, cgal_dec_sum = 0;
  for (std::size_t k = model.levels.size() - 1; k-- > 0;) {
    const Level& lv = model.levels[k];
    const VerticalError e = measure_vertical_error(lv.mesh, model.points, samples);
    Row r;
    r.stage = "level eps " + fmtd("%g", lv.tolerance) + " m";
    r.s = stats[k].seconds;
    r.vertices = std::to_string(stats[k].vertices);
    r.triangles = std::to_string(stats[k].triangles);
    r.err = fmtd("%.3f", e.max) + (e.outside ? " (" + std::to_string(e.outside) + " outside)" : "");
    res.triangles.insert(res.triangles.begin(), stats[k].triangles);
    tnm_dec_sum += stats[k].seconds;
    if (with_cgal) {
      cgal_dec_sum += cg[k].seconds;
      r.ratio_t = fmtd("%.3f", stats[k].seconds / cg[k].seconds);
      const bool reached = cg[k].vertices <= stats[k].vertices * 21 / 20;
      r.ratio_e = std::string(reached ? "" : "n/a, count not reached: ") + fmtd("%.3f", cg[k].err.max > 0 ? e.max / cg[k].err.max : NAN) + " (CGAL " + std::to_string(cg[k].vertices) +
                  " v, " + std::to_string(cg[k].triangles) + " t, max " + fmtd("%.3f", cg[k].err.max) + " m" +
                  (cg[k].err.outside ? ", " + std::to_string(cg[k].err.outside) + " outside" : "") + ")";
    }
    if (!reference_triangles.empty()) {
      const double ratio = double(stats[k].triangles) / double(reference_triangles[k]);
      r.note = "vs greedy insertion " + std::to_string(reference_triangles[k]) + ": " + fmtd("%.3f", ratio) + (ratio <= 1.0 ? " (ok)" : " (MISSED <= 1.00)");
    }
    add(r);
  }
  {
    Row r;
    r.cs = name;
    r.stage = "decimate (all levels)";
    r.s = decimate_s;
    r.rss = fmtd("%.0f", decimate_mb);
    if (with_cgal) r.ratio_t = fmtd("%.3f", tnm_dec_sum / cgal_dec_sum) + " (CGAL " + fmtd("%.2f s", cgal_dec_sum) + ")";
    g_rows.push_back(r);
  }
  if (!with_cgal) g_rows.back().note = "CGAL baseline skipped above " + std::to_string(cgal_max_cells) + " cells (time budget)";

  g_rows.insert(g_rows.end(), io_rows.begin(), io_rows.end());

  Row tr;
  tr.cs = name;
  tr.stage = "**total**";
  tr.s = total;
  tr.cells_s = cells / total;
  tr.rss = fmtd("%.0f", peak);
  tr.note = fmtd("%.0f cells, ", cells) + fmtd("%.0f B/cell peak over the ", (peak - base_mb) * 1048576.0 / cells) +
            fmtd("%.0f MB RSS before the case", base_mb);
  g_rows.push_back(tr);
  for (auto& r : g_rows)
    if (r.cs == name && std::isnan(r.cells_s) && r.s > 0 && r.stage.rfind("level", 0) != 0) r.cells_s = cells / r.s;
  res.total_s = total;
  res.peak_mb = peak - base_mb;
  fs::remove_all(out);
  return res;
}

void print_table() {
  std::printf("| case | stage | s | Mcells/s/core | vertices | triangles | max err (m) | peak RSS (MB) | tnm÷CGAL time | tnm÷CGAL max err | note |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---|---|---|\n");
  for (const Row& r : g_rows)
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", r.cs.c_str(), r.stage.c_str(), fmtd("%.3f", r.s).c_str(),
                fmtd("%.3f", r.cells_s / 1e6).c_str(), r.vertices.c_str(), r.triangles.c_str(), r.err.c_str(), r.rss.c_str(),
                r.ratio_t.c_str(), r.ratio_e.c_str(), r.note.c_str());
}

// One case by name: its inputs (generated into work, or the shared data) and its run.
CaseResult run_named_case(const std::string& name, std::size_t cgal_max, const fs::path& work) {
  const fs::path src = TNM_SOURCE_DIR;
  for (int m : {0, 1, 4, 16}) {
    const int side = m == 0 ? 500 : static_cast<int>(std::lround(std::sqrt(m * 1e6)));
    const std::string size = m == 0 ? "0.25M" : std::to_string(m) + "M";
    if (name == "fractal " + size) {
      JobConfig cfg =
          write_synthetic(make_synthetic(side, 1000 + m, false), work / ("in" + std::to_string(m)), name);
      return run_case(name, cfg, cgal_max, work);
    }
    if (name == "flat lake " + size && m <= 1) {
      JobConfig cfg = write_synthetic(make_synthetic(side, 1000 + m, true), work / "lake", name);
      return run_case(name, cfg, cgal_max, work);
    }
  }
  if (name == "jacksboro") {  // no networks, certified 1, 5, 20 m
    JobConfig cfg = load_config(src / "configs/ci-smoke.yaml");
    cfg.tiling.tile_size = 0;
    cfg.networks.clear();
    cfg.levels.tolerances = {1, 5, 20};
    return run_case("jacksboro", cfg, cgal_max, work, {23845, 112427, 227342});
  }
  if (name == "jacksboro networks") {  // the same with rivers and lakes forced in
    JobConfig cfg = load_config(src / "configs/ci-smoke.yaml");
    cfg.tiling.tile_size = 0;
    cfg.levels.tolerances = {1, 5, 20};
    cfg.networks = dem_rivers_and_lakes(cfg.terrain.at(0).path, work / "jacksboro_networks");
    return run_case("jacksboro networks", cfg, cgal_max, work);
  }
  if (name == "rockies_north") {
    JobConfig cfg = load_config(src / "configs/demo.yaml");
    cfg.tiling.tile_size = 0;
    return run_case("rockies_north", cfg, cgal_max, work);
  }
  throw ConfigError("tnm_bench: no case named '" + name + "'");
}

// Each case runs in a process of its own (this program with --case NAME), as tnm runs
// one job per process: its peak memory then owes nothing to the heap an earlier case
// left behind. The child sends its rows and result back as tab-separated lines.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n') c = ' ';
  return s;
}

void print_case(const CaseResult& r) {
  for (const Row& w : g_rows)
    std::printf("ROW\t%s\t%s\t%.17g\t%.17g\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", one_line(w.cs).c_str(),
                one_line(w.stage).c_str(), w.s, w.cells_s, one_line(w.vertices).c_str(),
                one_line(w.triangles).c_str(), one_line(w.err).c_str(), one_line(w.rss).c_str(),
                one_line(w.ratio_t).c_str(), one_line(w.ratio_e).c_str(), one_line(w.note).c_str());
  std::printf("RESULT\t%.17g\t%.17g\t%.17g", r.cells, r.total_s, r.peak_mb);
  for (std::size_t t : r.triangles) std::printf("\t%zu", t);
  std::printf("\n");
}

CaseResult run_case_in_child(const std::string& name, std::size_t cgal_max, const fs::path& work) {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) throw RuntimeError("tnm_bench: cannot find its own executable");
  self[n] = '\0';
  const auto quote = [](const std::string& a) {
    std::string q = "'";
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const std::string cmd = quote(self) + " --case " + quote(name) + " --work " + quote(work.string()) +
                          " --cgal-max-cells " + std::to_string(cgal_max);
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) throw RuntimeError("tnm_bench: cannot run " + cmd);
  std::string out;
  char buf[65536];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, got);
  const int status = ::pclose(f);
  if (status != 0) throw RuntimeError("tnm_bench: case '" + name + "' failed (" + cmd + ")");
  CaseResult r;
  bool have = false;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
    // getline gives no field after a trailing tab: a row without a note (the level,
    // decimate and export rows) would otherwise be dropped.
    if (!line.empty() && line.back() == '\t') f.emplace_back();
    if (!f.empty() && f[0] == "ROW" && f.size() >= 12) {
      Row w;
      w.cs = f[1];
      w.stage = f[2];
      w.s = std::strtod(f[3].c_str(), nullptr);
      w.cells_s = std::strtod(f[4].c_str(), nullptr);
      w.vertices = f[5];
      w.triangles = f[6];
      w.err = f[7];
      w.rss = f[8];
      w.ratio_t = f[9];
      w.ratio_e = f[10];
      w.note = f[11];
      g_rows.push_back(w);
    } else if (!f.empty() && f[0] == "RESULT" && f.size() >= 4) {
      r.cells = std::strtod(f[1].c_str(), nullptr);
      r.total_s = std::strtod(f[2].c_str(), nullptr);
      r.peak_mb = std::strtod(f[3].c_str(), nullptr);
      for (std::size_t i = 4; i < f.size(); ++i)
        r.triangles.push_back(std::strtoull(f[i].c_str(), nullptr, 10));
      have = true;
    }
  }
  if (!have) throw RuntimeError("tnm_bench: case '" + name + "' gave no result");
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // As tnm does: each case runs in a process of its own (--case), one job per process.
  tnm::reexec_with_huge_pages(argv, tnm::HeapUse::one_job);
  bool quick = false;
  std::vector<int> sizes;  // millions of cells (0 = 0.25M)
  std::size_t cgal_max = 4200000;
  fs::path work = fs::temp_directory_path() / "tnm_bench";
  std::string tiled = "n/a (tiled pipeline not run)";
  std::optional<std::pair<fs::path, double>> gen_tiled;
  std::string one_case;  // --case NAME: run that case alone and print it for the parent
  int gen_tiles_per_side = 3;
  bool gen_points = false;  // --points: the terrain as a CSV of the posts, each moved up to 3 m
  std::string tiled_points;
  std::uint32_t gen_seed = 4242;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") quick = true;
    else if (a == "--sizes" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string x;
      while (std::getline(ss, x, ',')) sizes.push_back(std::atoi(x.c_str()));
    } else if (a == "--cgal-max-cells" && i + 1 < argc) cgal_max = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--work" && i + 1 < argc) work = argv[++i];
    else if (a == "--case" && i + 1 < argc)
      one_case = argv[++i];
    else if (a == "--tiled" && i + 1 < argc) tiled = argv[++i];
    else if (a == "--seed" && i + 1 < argc)
      gen_seed = static_cast<std::uint32_t>(std::strtoul(argv[++i], nullptr, 10));
    else if (a == "--points")
      gen_points = true;
    else if (a == "--tiled-points" && i + 1 < argc)
      tiled_points = argv[++i];
    else if (a == "--gen-tiled" && i + 2 < argc) {
      gen_tiled = {{argv[i + 1], std::atof(argv[i + 2])}};
      i += 2;
      if (i + 1 < argc && argv[i + 1][0] != '-') gen_tiles_per_side = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: tnm_bench [--quick] [--sizes 1,4,16] [--cgal-max-cells N] [--work DIR] [--tiled "
                   "TEXT] [--tiled-points TEXT] | --gen-tiled DIR CELLS [K] [--seed N] [--points]\n");
      return 2;
    }
  }
  g_laps = std::make_shared<LapSink>();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("tnm", g_laps));
  spdlog::set_level(spdlog::level::warn);
  GDALAllRegister();
  try {
    if (gen_tiled) {  // files + a YAML config with tiles for `tnm run` (run.sh times it)
      const int side = static_cast<int>(std::lround(std::sqrt(gen_tiled->second)));
      const fs::path dir = fs::absolute(gen_tiled->first);
      JobConfig cfg = write_synthetic(make_synthetic(side, gen_seed, false), dir, "tiled");
      std::ofstream y(dir / "job.yaml");
      // K x K tiles (K = gen_tiles_per_side; 3 unless given).
      // Points moved up to 3 m reach 3 m beyond the posts on each side.
      const double tile = ((side - 1) * 10.0 + (gen_points ? 6.0 : 0.0)) / gen_tiles_per_side + 1;
      y << "job: {name: tiled, output: out, threads: 0}\ncrs: EPSG:32633\nterrain:\n";
      if (gen_points) {
        // Scattered points as LiDAR exports come: the posts in row order, each moved up
        // to 3 m (seeded), one "x,y,z" line each.
        const Synthetic syn = make_synthetic(side, gen_seed, false);
        test::Rng rng(gen_seed + 7);
        std::FILE* f = std::fopen((dir / "points.csv").c_str(), "w");
        if (!f) throw std::runtime_error("cannot write " + (dir / "points.csv").string());
        std::fprintf(f, "x,y,z\n");
        for (int r = 0; r < syn.grid.rows; ++r)
          for (int c = 0; c < syn.grid.cols; ++c) {
            const Vec3 p = syn.grid.post(c, r);
            const double dx = rng.uniform(-3, 3), dy = rng.uniform(-3, 3);
            std::fprintf(f, "%.3f,%.3f,%.3f\n", p.x + dx, p.y + dy, p.z);
          }
        if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + (dir / "points.csv").string());
        y << "  - {path: points.csv, kind: points, crs: 'EPSG:32633'}\n";
      } else {
        y << "  - path: dem.tif\n";
      }
      y << "networks:\n";
      for (const auto& n : cfg.networks)
        y << "  - {name: " << n.name << ", path: " << n.path.filename().string() << ", class: "
          << (n.cls == NetworkClass::river ? "river" : n.cls == NetworkClass::lake ? "lake" : "road") << ", z: sample}\n";
      y << "tiling: {tile_size: " << tile << ", halo: 100}\nlevels:\n  tolerances: [1, 5, 20]\n";
      if (!cfg.rules.bridges.empty()) y << "rules:\n  bridges: [[road, river]]\n";
      y << "outputs:\n  - {format: ply, level: 0}\n";
      std::printf("%s\n", (dir / "job.yaml").c_str());
      return 0;
    }
    fs::create_directories(work);
    if (!one_case.empty()) {
      print_case(run_named_case(one_case, cgal_max, work));
      return 0;
    }
    if (sizes.empty()) sizes = quick ? std::vector<int>{0} : std::vector<int>{1, 4, 16};
    std::map<std::string, CaseResult> R;
    for (int m : sizes) {
      const std::string name = m == 0 ? "fractal 0.25M" : "fractal " + std::to_string(m) + "M";
      R[name] = run_case_in_child(name, cgal_max, work);
    }
    {
      const std::string name = quick ? "flat lake 0.25M" : "flat lake 1M";
      R[name] = run_case_in_child(name, cgal_max, work);
      const std::string ref = quick ? "fractal 0.25M" : "fractal 1M";
      if (R.count(ref)) {
        const double speed = (R[name].cells / R[name].total_s) / (R[ref].cells / R[ref].total_s);
        g_summary.push_back("flat lake speed " + fmtd("%.2f", speed) + "x of fractal (" + (speed >= 0.5 ? "met" : "MISSED") + " >= 0.5)");
      }
    }
    {
      const CaseResult r = run_case_in_child("jacksboro", cgal_max, work);
      bool ok = r.triangles.size() == 3;
      const std::size_t ref[3] = {23845, 112427, 227342};
      double worst = 0;
      for (std::size_t k = 0; ok && k < 3; ++k) worst = std::max(worst, double(r.triangles[k]) / ref[k]);
      g_summary.push_back("jacksboro triangles / greedy worst " + fmtd("%.3f", worst) + (worst <= 1.0 ? " (met)" : " (MISSED <= 1.00)"));
      // With rivers and lakes forced in: within 1.10 of the network-free count per level.
      const CaseResult n = run_case_in_child("jacksboro networks", cgal_max, work);
      double growth = 0;
      ok = ok && n.triangles.size() == 3;
      for (std::size_t k = 0; ok && k < 3; ++k)
        growth = std::max(growth, double(n.triangles[k]) / r.triangles[k]);
      g_summary.push_back("jacksboro with rivers and lakes / without, worst level " + fmtd("%.3f", growth) +
                          (ok && growth <= 1.10 ? " (met <= 1.10)" : " (MISSED <= 1.10)"));
    }
    run_case_in_child("rockies_north", cgal_max, work);
    // Scaling: seconds per cell relative to the smallest synthetic size vs log n.
    std::vector<std::pair<double, double>> sc;
    for (auto& [n, r] : R)
      if (n.rfind("fractal", 0) == 0) sc.push_back({r.cells, r.total_s / r.cells});
    std::sort(sc.begin(), sc.end());
    if (sc.size() >= 2) {
      const double growth = sc.back().second / sc.front().second, logr = std::log(sc.back().first) / std::log(sc.front().first);
      g_summary.push_back("time/cell growth " + fmtd("%.0f", sc.front().first) + ".." + fmtd("%.0f", sc.back().first) + " cells " +
                          fmtd("%.2f", growth) + "x vs log n " + fmtd("%.2f", logr) + "x (" + (growth <= logr ? "met" : "MISSED") + ")");
    }
    double worst_bpc = 0;
    for (auto& [n, r] : R) worst_bpc = std::max(worst_bpc, r.peak_mb * 1048576.0 / r.cells);
    g_summary.push_back("peak " + fmtd("%.0f", worst_bpc) + " B/cell synthetic, above pre-case RSS (" + (worst_bpc <= 150 ? "met" : "MISSED") + " <= 150)");
    if (R.count("fractal 4M")) {
      const auto& r = R["fractal 4M"];
      const double t42 = r.total_s / r.cells * 4.2e6;
      g_summary.push_back("4.2M-cell job est. " + fmtd("%.1f", t42) + " s 1 thread (" + (t42 <= 9 ? "met" : "MISSED") + " <= 9 s), " +
                          fmtd("%.2f", r.cells / r.total_s / 1e6) + " M cells/s/core");
    }
    // The `tnm run` timings run.sh measured: a row and a summary entry each.
    const auto run_row = [](const std::string& name, const std::string& key, const std::string& note) {
      Row r;
      r.cs = name;
      r.stage = "threads 1 vs 2";
      r.note = note;
      g_rows.push_back(r);
      g_summary.push_back(key + ": " + note);
    };
    run_row("tiled tnm run", "tiled", tiled);
    if (!tiled_points.empty()) run_row("tiled tnm run, points", "tiled points", tiled_points);
    print_table();
    std::printf("\n**summary:** ");
    for (std::size_t i = 0; i < g_summary.size(); ++i) std::printf("%s%s", i ? "; " : "", g_summary[i].c_str());
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tnm_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
