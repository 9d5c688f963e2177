#include "app/export_area.hpp"

#include <fmt/format.h>

#include <iostream>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "export/store_export.hpp"
#include "store/manifest.hpp"

namespace tnm {

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

int resolve_level(const Manifest& m, std::optional<int> level, std::optional<double> tolerance,
                  bool default_finest) {
  const int nlev = static_cast<int>(m.levels.size());
  if (nlev == 0) throw RuntimeError("export: the manifest lists no levels");
  if (level && tolerance) throw ConfigError("export: give --level or --tolerance, not both");
  if (level) {
    if (*level < 0 || *level >= nlev)
      throw ConfigError(
          fmt::format("--level: {} is out of range (expected 0..{}; 0 is the coarsest)", *level, nlev - 1));
    return *level;
  }
  if (tolerance) {
    for (int k = 0; k < nlev; ++k)
      if (m.levels[k].tolerance <= *tolerance) return k;
    throw ConfigError(fmt::format("--tolerance: no level has ε ≤ {}", *tolerance));
  }
  if (default_finest) return nlev - 1;
  throw ConfigError("export: --level K or --tolerance E is required");
}

namespace {}  // namespace

void add_export_area_options(CLI::App& exp, ExportAreaArgs& a) {
  exp.add_option("--aoi", a.aoi, "area of interest minx,miny,maxx,maxy in the store's CRS (or --aoi-crs)");
  exp.add_option(
      "--aoi-crs", a.aoi_crs,
      "CRS of --aoi (EPSG:n, WKT or PROJ; lon,lat order for EPSG:4326): its box becomes the polygon "
      "it covers in the store's CRS");
  exp.add_option("--aoi-file", a.aoi_file, "area of interest: the polygons of a vector file (any CRS)");
  exp.add_flag("--whole-triangles", a.whole_triangles,
               "keep whole every triangle that meets the AOI (no clip)");
  exp.add_option("--crs", a.crs, "reproject the output (EPSG:n, WKT or PROJ); z unchanged");
  exp.add_option("--resolution", a.resolution, "geotiff pixel size in the output CRS's units");
  exp.add_flag("--network-graph", a.network_graph, "the networks' topology (geojson or graphml)");
}

bool export_area_handles(const std::string& format, const ExportAreaArgs& a) {
  const bool area =
      !a.aoi.empty() || !a.aoi_file.empty() || !a.aoi_crs.empty() || !a.crs.empty() || a.whole_triangles;
  if (format == "tiles3d" && !a.network_graph && (area || a.resolution > 0))
    throw ConfigError(
        "--format tiles3d writes every level whole in ECEF: drop --aoi, --aoi-crs, --aoi-file, "
        "--whole-triangles, --crs and --resolution");
  if (format == "glb") return area || a.network_graph;
  return a.network_graph || is_store_export_format(format);
}

int run_export_area(const std::string& store, std::optional<int> level, std::optional<double> tolerance,
                    const std::string& format, const std::string& output, const std::string& networks,
                    const ExportAreaArgs& a, bool local, bool ellipsoidal) {
  Timer timer;
  const Manifest m = read_manifest(store);
  StoreExport r;
  r.store = store;
  r.level = static_cast<std::size_t>(resolve_level(m, level, tolerance, a.network_graph));
  r.format = format;
  r.out = output;
  r.networks = split_names(networks);
  if (!a.aoi.empty() && !a.aoi_file.empty()) throw ConfigError("export: give --aoi or --aoi-file, not both");
  if (a.whole_triangles && a.aoi.empty() && a.aoi_file.empty())
    throw ConfigError("--whole-triangles: needs --aoi or --aoi-file");
  if (!a.aoi_crs.empty() && a.aoi.empty()) throw ConfigError("--aoi-crs: needs --aoi (a box in that CRS)");
  if (!a.aoi.empty()) {
    const Aoi box = parse_aoi_box(a.aoi);
    r.aoi = a.aoi_crs.empty() ? box : aoi_box_in_crs(box.bounds(), a.aoi_crs, m.crs_wkt);
  }
  if (!a.aoi_file.empty()) r.aoi = read_aoi_file(a.aoi_file, m.crs_wkt);
  r.mode = a.whole_triangles ? ClipMode::whole_triangles : ClipMode::exact;
  r.crs = a.crs;
  r.resolution = a.resolution;
  r.network_graph = a.network_graph;
  r.local = local;
  r.ellipsoidal_heights = ellipsoidal;
  const StoreExportReport rep = export_store(r);
  std::string what;
  if (a.network_graph) {
    what = fmt::format("network graph: {} nodes ({} tile nodes merged), {} links", rep.graph_nodes,
                       rep.graph_merged, rep.graph_edges);
  } else {
    if (format != "geojson") what = fmt::format("{} vertices, {} triangles", rep.vertices, rep.triangles);
    if (format == "gpkg" || format == "landxml" || format == "geojson")
      what += fmt::format("{}{} link parts, {} nodes", what.empty() ? "" : ", ", rep.link_parts, rep.nodes);
  }
  std::cout << fmt::format(
      "exported level {} (ε = {} m) to {}: {}; {}; read {} of {} tiles{}; CRS {}; {:.2f} s, peak memory "
      "{:.1f} MiB\n",
      r.level, rep.tolerance, output, format, what, rep.tiles_read, rep.tiles_total,
      r.aoi ? (a.whole_triangles ? " (AOI, whole triangles)" : " (AOI, clipped)") : "", rep.crs,
      timer.seconds(), peak_rss_bytes() / 1048576.0);
  return 0;
}

}  // namespace tnm
