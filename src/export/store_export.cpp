#include "export/store_export.hpp"

#include <algorithm>
#include <map>

#include "core/error.hpp"
#include "core/log.hpp"
#include "export/extract_writers.hpp"
#include "export/level_extract.hpp"
#include "export/network_graph.hpp"
#include "export/reproject.hpp"
#include "export/store_tiles.hpp"
#include "export/write_glb.hpp"
#include "io/crs.hpp"

namespace tnm {
namespace {

const std::vector<std::string> kLevelFormats = {"ply", "obj", "gpkg", "glb", "landxml", "geotiff", "geojson"};
const std::vector<std::string> kGraphFormats = {"geojson", "graphml"};

std::string list(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? (i + 1 == v.size() ? " or " : ", ") : "") + v[i];
  return s;
}

// The glb writer's network lines from the extract's link parts. An end lifted to a
// node's own z (a bridge deck) is put back on the surface: glb lines lie exactly on
// the terrain's vertices (export/write_glb.hpp).
std::vector<NetworkLines> glb_lines(const LevelExtract& x) {
  std::vector<NetworkLines> out;
  for (const ExtractNetwork& net : x.networks) {
    std::map<std::pair<std::uint32_t, NodeId>, double> ground;
    for (const ExtractNode& n : net.nodes)
      if (n.has_position && n.has_own_z) ground[{n.tile, n.id}] = n.position.z;
    NetworkLines lines;
    lines.name = net.name;
    lines.cls = net.cls;
    std::vector<Vec3> pts;
    for (const ExtractLink& l : net.links) {
      if (l.points.size() < 2) continue;
      pts = l.points;
      if (const auto it = ground.find({l.tile, l.from}); it != ground.end()) pts.front().z = it->second;
      if (const auto it = ground.find({l.tile, l.to}); it != ground.end()) pts.back().z = it->second;
      lines.add_polyline(pts);
    }
    out.push_back(std::move(lines));
  }
  return out;
}

void write_glb_extract(LevelExtract& x, bool local, bool ellipsoidal, const std::filesystem::path& out) {
  const std::string what = out.string();
  const GltfFrame frame = local ? GltfFrame::local()
                                : GltfFrame::ecef(x.crs_wkt, what,
                                                  ellipsoidal ? GltfFrame::Heights::ellipsoidal
                                                              : GltfFrame::Heights::orthometric);
  GlbMeta meta;
  meta.tolerance = x.tolerance;
  if (!x.crs_wkt.empty()) {
    try {
      meta.crs_name = crs_name(x.crs_wkt);
    } catch (const Error&) {
      meta.crs_name = "unknown";  // only a label in asset.extras
    }
  }
  std::vector<NetworkLines> lines = glb_lines(x);
  write_glb(glb_content(std::move(x.surface), std::move(lines), frame, what), meta, out);
}

}  // namespace

bool is_store_export_format(const std::string& format, bool network_graph) {
  const auto& v = network_graph ? kGraphFormats : kLevelFormats;
  return std::find(v.begin(), v.end(), format) != v.end();
}

std::string store_export_extension(const std::string& format) {
  if (format == "landxml") return "xml";
  if (format == "geotiff") return "tif";
  return format;
}

bool export_store_output(const std::filesystem::path& store, const std::string& format, std::size_t level,
                         const std::filesystem::path& out) {
  if (format == "geotiff") {
    spdlog::warn(
        "outputs: geotiff needs a pixel size, which outputs: cannot give yet; skipped (run `tnm export {} "
        "--level {} --format geotiff --resolution R -o {}`)",
        store.string(), level, out.string());
    return false;
  }
  StoreExport r;
  r.store = store;
  r.level = level;
  r.format = format;
  r.out = out;
  export_store(r);
  return true;
}

StoreExportReport export_store(const StoreExport& r) {
  if (!is_store_export_format(r.format, r.network_graph))
    throw ConfigError("--format: '" + r.format + "' is not supported" +
                      (r.network_graph ? " with --network-graph (expected " + list(kGraphFormats) + ")"
                                       : " here (expected " + list(kLevelFormats) + ")"));
  if (r.format == "geotiff" && !(r.resolution > 0))
    throw ConfigError("--resolution: geotiff needs a pixel size > 0 in the output CRS's units");
  const bool networks_only = r.network_graph || r.format == "geojson";
  // Resolve the target CRS before reading any tile, so a bad --crs fails fast.
  std::string target_text = r.crs;
  if (target_text.empty() && networks_only && r.format == "geojson") target_text = "EPSG:4326";
  const std::string target_wkt = target_text.empty() ? std::string() : resolve_crs(target_text, "--crs");

  StoreTiles st = store_tiles(r.store, r.aoi ? std::optional<Box2>(r.aoi->bounds()) : std::nullopt, r.level);
  StoreExportReport rep;
  rep.tiles_total = st.total;
  rep.tiles_read = st.tiles.size();
  if (st.tiles.size() == 0)
    throw ConfigError(r.aoi ? "--aoi: the area of interest meets no tile of the store"
                            : "export: the store has no tiles");
  ExtractOptions eo;
  eo.level = r.level;
  eo.networks = r.networks;
  eo.aoi = r.aoi ? &*r.aoi : nullptr;
  eo.mode = r.mode;
  eo.surface = !networks_only;
  LevelExtract x = extract_level(st.tiles, eo);
  if (!networks_only && r.aoi && x.surface.triangles.empty())
    throw ConfigError("--aoi: the area of interest leaves no triangle of level " + std::to_string(r.level));
  rep.tolerance = x.tolerance;
  // The graph's lengths are measured in the store's CRS, before any reprojection.
  NetworkGraph g;
  if (r.network_graph) g = build_network_graph(x);
  if (!target_wkt.empty()) reproject(x, target_wkt);
  rep.crs = epsg_code_of(x.crs_wkt);
  if (rep.crs.empty()) rep.crs = target_wkt.empty() ? "the store's CRS" : target_text;
  rep.vertices = x.surface.vertices.size();
  rep.triangles = x.surface.triangles.size();
  rep.welded = x.welded;
  for (const auto& n : x.networks) {
    rep.link_parts += n.links.size();
    rep.nodes += n.nodes.size();
  }
  rep.bridges = x.bridges.size();
  if (r.out.has_parent_path()) std::filesystem::create_directories(r.out.parent_path());
  if (r.network_graph) {
    rep.graph_nodes = g.nodes.size();
    rep.graph_edges = g.edges.size();
    rep.graph_merged = g.merged;
    if (r.format == "graphml")
      write_graphml(g, x, r.out);
    else
      write_graph_geojson(g, x, r.out);
    return rep;
  }
  if (r.local && r.format != "glb") throw ConfigError("--local applies to --format glb only");
  if (r.format == "ply")
    write_ply(x.surface, r.out);
  else if (r.format == "glb")
    write_glb_extract(x, r.local, r.ellipsoidal_heights, r.out);
  else if (r.format == "obj")
    write_obj(x.surface, r.out);
  else if (r.format == "gpkg")
    write_gpkg(x, r.out);
  else if (r.format == "landxml")
    write_landxml(x, r.out);
  else if (r.format == "geotiff")
    write_geotiff(x, GeoTiffOptions{r.resolution}, r.out);
  else
    write_geojson(x, r.out);
  return rep;
}

}  // namespace tnm
