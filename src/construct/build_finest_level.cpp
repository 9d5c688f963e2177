// build_finest_level: the construction of T_N, read top to bottom as DESIGN.md
// section 3 lists it. Each step is its own file and works on flat arrays in the pre-id
// space of work_points.hpp; CGAL is used by sample_heights.cpp and cdt_build.cpp only.
#include "construct/build_finest_level.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <cmath>
#include <ctime>

#include "construct/cdt_build.hpp"
#include "construct/lake_index.hpp"
#include "construct/lakes.hpp"
#include "construct/network_heights.hpp"
#include "construct/network_parts.hpp"
#include "construct/orient.hpp"
#include "construct/river_profile.hpp"
#include "construct/snap.hpp"
#include "construct/tile_support.hpp"
#include "construct/to_model.hpp"
#include "construct/topology.hpp"
#include "construct/work_points.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"

namespace tnm {
namespace {

void validate_terrain(const TerrainSamples& terrain) {
  const auto& p = terrain.points;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || !std::isfinite(p[i].z))
      throw InputError(fmt::format("terrain: sample {} ({}, {}, {}) is not finite", i, p[i].x, p[i].y, p[i].z));
  if (all_collinear(p))
    throw InputError(fmt::format("terrain: {} samples, fewer than 3 of them non-collinear; nothing to triangulate",
                                 p.size()));
  if (terrain.grid_cols > 0 &&
      terrain.post_index.size() != static_cast<std::size_t>(terrain.grid_cols) * terrain.grid_rows)
    throw InputError(fmt::format("terrain: raster grid {} x {} but {} post indices", terrain.grid_cols,
                                 terrain.grid_rows, terrain.post_index.size()));
  if (!terrain.point_flags.empty() && terrain.point_flags.size() != p.size())
    throw InputError(fmt::format("terrain: {} samples but {} point flags", p.size(), terrain.point_flags.size()));
}

// Terrain samples first (flagged: point_flags, 0 read as kPointTerrain; without
// point_flags kPointTerrain and the raster grid's corners kPointCorner), then the
// network vertices (flags set when the triangulation gives them a vertex of their own).
// With `own` (terrain.points, given up by the caller) its storage is reused.
WorkPoints initial_points(const TerrainSamples& terrain, std::vector<Vec3>* own, const NetworkParts& net) {
  WorkPoints w;
  const std::size_t T = terrain.points.size();
  w.first_network = static_cast<std::uint32_t>(T);
  w.first_steiner = static_cast<std::uint32_t>(T + net.size());
  // Room for the Steiner vertices the CDT appends, so that they do not reallocate (and
  // copy) every point.
  const std::size_t room = T + 2 * net.size() + 1024;
  if (own && own->capacity() >= room) {
    w.xyz = std::move(*own);
  } else {
    w.xyz.reserve(room);
    w.xyz.insert(w.xyz.end(), terrain.points.begin(), terrain.points.end());
    if (own) std::vector<Vec3>().swap(*own);
  }
  w.xyz.insert(w.xyz.end(), net.xyz.begin(), net.xyz.end());
  w.flags.reserve(room);
  w.flags.assign(T, kPointTerrain);
  w.caller_fixed = !terrain.point_flags.empty();
  if (w.caller_fixed)
    for (std::size_t i = 0; i < T; ++i)
      if (terrain.point_flags[i] != 0) w.flags[i] = terrain.point_flags[i];
  w.flags.resize(T + net.size(), 0);
  if (terrain.grid_cols > 0 && terrain.grid_rows > 0 && terrain.point_flags.empty()) {
    const std::size_t cols = terrain.grid_cols, rows = terrain.grid_rows;
    for (const std::size_t post : {std::size_t{0}, cols - 1, (rows - 1) * cols, rows * cols - 1}) {
      const std::uint32_t i = terrain.post_index[post];
      if (i != kNone && i < T) w.flags[i] |= kPointCorner;
    }
  }
  return w;
}

// flatten_vertices_in_lakes and apply_lakes_to_samples against the whole lakes.
void flatten_vertices_in_whole_lakes(NetworkParts& net, const LakeLevels& lakes) {
  for (const NetworkPart& part : net.parts) {
    if (part.cls == NetworkClass::lake) continue;
    for (std::uint32_t v = part.begin; v < part.end; ++v) {
      if (part.cls != NetworkClass::river && !net.sampled[v]) continue;
      if (const auto level = lakes.level_at(net.xyz[v].xy())) {
        net.xyz[v].z = *level;
        net.lake[v] = 1;
      }
    }
  }
}

// The caller's own samples are as it classified them against the same lakes (a tile's:
// tile_samples); its fixed points (border and corner points) are classified here.
void apply_whole_lakes_to_samples(WorkPoints& points, const LakeLevels& lakes, bool drop_interior,
                                  ConstructionReport* report) {
  for (std::uint32_t i = 0; i < points.first_network; ++i) {
    if (!(points.flags[i] & kFixedPointFlags)) {
      report->samples_lake_set += (points.flags[i] & kPointLake) != 0;
      continue;
    }
    const auto level = lakes.level_at(points.xyz[i].xy());
    if (!level) continue;
    if (drop_interior && !(points.flags[i] & kFixedPointFlags)) {
      points.flags[i] = 0;
      ++report->samples_lake_dropped;
    } else {
      points.xyz[i].z = *level;
      points.flags[i] |= kPointLake;
      ++report->samples_lake_set;
    }
  }
}

// own: terrain.points when the caller gives them up (read before step 2, then moved).
TNModel build(const TerrainSamples& terrain, std::vector<Vec3>* own, const std::vector<NetworkData>& networks,
              const RulesSection& rules, const std::string& crs_wkt, const LakeLevels* whole_lakes) {
  Timer total, step;
  std::clock_t cpu = std::clock();
  // Page faults per step: on a VM a fresh page costs more than the work done in it.
  auto faults = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<long>(u.ru_minflt + u.ru_majflt);
  };
  long faulted = faults();
  auto lap = [&](const char* what) {
    const std::clock_t now = std::clock();
    const long f = faults();
    spdlog::debug("construct: {} {:.3f} s ({:.3f} s cpu, {} page faults)", what, step.seconds(),
                  static_cast<double>(now - cpu) / CLOCKS_PER_SEC, f - faulted);
    step.reset();
    cpu = now;
    faulted = f;
  };
  ConstructionReport report;
  report.samples_read = terrain.points.size();
  report.samples_nodata = terrain.nodata_skipped;
  report.samples_duplicate = terrain.duplicates_skipped;
  validate_terrain(terrain);

  // 1. Heights of the networks: sampled, lake levels, vertices inside lakes.
  NetworkParts net = gather_network_parts(networks, &report.warnings);
  const std::vector<Lake> lakes = resolve_network_heights(net, networks, terrain.points, &report.warnings);
  const LakeIndex lake_index(whole_lakes ? std::vector<LakeRing>{} : lake_rings(net, lakes));
  if (whole_lakes)
    flatten_vertices_in_whole_lakes(net, *whole_lakes);
  else
    flatten_vertices_in_lakes(net, lake_index, lakes);
  lap("network heights");

  // 2. Snap, 3. lakes: which terrain samples stay, and at what height.
  WorkPoints points = initial_points(terrain, own, net);
  report.samples_snapped = snap_samples(points, net, rules.snap);
  if (whole_lakes)
    apply_whole_lakes_to_samples(points, *whole_lakes, rules.lakes_drop_interior, &report);
  else
    apply_lakes_to_samples(points, lake_index, lakes, rules.lakes_drop_interior, &report);
  lap("snap and lakes");

  // 4. The constrained Delaunay triangulation.
  CdtResult cdt = build_cdt(points, net, terrain.grid_cols > 0 ? &terrain : nullptr);
  report.samples_duplicate += cdt.duplicates;
  lap("cdt");

  // A crossing that found no room in the triangulation went to the nearer end of the
  // edge it crossed: by a rounding that is nothing, farther the networks are re-routed.
  if (cdt.snap_max > 1e-6)
    report.warnings.push_back(
        fmt::format("construct: a crossing of two networks at ({:.3f}, {:.3f}) was moved {:.3f} m onto an "
                    "existing vertex "
                    "(a degenerate triangle there); both networks run through that vertex",
                    cdt.snap_at.x, cdt.snap_at.y, cdt.snap_max));

  // 5. Nodes, links, bridges and vertex heights; 6. river profiles.
  Topology topo = build_topology(net, cdt, networks, rules, points);
  report.crossings = topo.crossings;
  report.junctions = topo.junctions;
  fix_river_profiles(topo, net, cdt, rules, points, &report);
  lap("topology and rivers");

  // 7. The finest level.
  const std::uint64_t intersections = cdt.intersections, snapped = cdt.intersections_snapped;
  TNModel model = to_model(std::move(points), std::move(cdt), std::move(topo), crs_wkt, std::move(report),
                           terrain.grid_cols > 0 ? &terrain : nullptr);
  lap("model");
  spdlog::debug("construct: {} points, {} triangles, {} intersections ({} snapped) in {:.3f} s",
                model.points.size(), model.finest().mesh.num_triangles(), intersections, snapped,
                total.seconds());
  return model;
}

}  // namespace

TNModel build_finest_level(const TerrainSamples& terrain, const std::vector<NetworkData>& networks,
                           const RulesSection& rules, const std::string& crs_wkt) {
  return build(terrain, nullptr, networks, rules, crs_wkt, nullptr);
}

TNModel build_finest_level(TerrainSamples&& terrain, const std::vector<NetworkData>& networks,
                           const RulesSection& rules, const std::string& crs_wkt,
                           const LakeLevels* whole_lakes) {
  return build(terrain, &terrain.points, networks, rules, crs_wkt, whole_lakes);
}

}  // namespace tnm
