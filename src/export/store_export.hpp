#pragma once
// export_store: one export of a store, end to end: pick the tiles that meet the AOI,
// extract the level (merge + clip, export/level_extract.hpp), reproject, write the
// format. The CLI's `tnm export` and the job's `outputs:` both go through it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "export/aoi.hpp"
#include "export/clip_level.hpp"

namespace tnm {

struct StoreExport {
  std::filesystem::path store;
  std::size_t level = 0;
  // ply | obj | gpkg | glb | landxml | geotiff | geojson; with network_graph: geojson | graphml.
  std::string format;
  std::filesystem::path out;
  std::vector<std::string> networks;  // empty: all
  std::optional<Aoi> aoi;             // in the store's CRS
  ClipMode mode = ClipMode::exact;
  // Target CRS as the user wrote it (EPSG:n, WKT, PROJ); empty: the store's, except
  // GeoJSON (also the graph's), which defaults to EPSG:4326 as RFC 7946 asks.
  std::string crs;
  double resolution = 0;       // geotiff pixel size in target CRS units (required)
  bool network_graph = false;  // the networks' topology instead of the level
  bool local = false;          // glb: frame coordinates in the (target) CRS instead of ECEF
  bool ellipsoidal_heights = false;  // glb on the globe: heights are ellipsoidal (else EGM96)
};

struct StoreExportReport {
  std::size_t tiles_read = 0, tiles_total = 0;
  std::size_t vertices = 0, triangles = 0, welded = 0;
  std::size_t link_parts = 0, nodes = 0, bridges = 0;
  std::size_t graph_nodes = 0, graph_edges = 0, graph_merged = 0;
  double tolerance = 0;
  std::string crs;  // the output's CRS ("EPSG:n" when known, else "store CRS")
};

// The formats export_store writes (network_graph false / true).
bool is_store_export_format(const std::string& format, bool network_graph = false);

// A job's `outputs:` entry of one of the formats only export_store writes (landxml,
// geojson, geotiff): the store's level `level` to `out`; true when written. geotiff
// needs a resolution, which the config does not have: it is skipped (false) with a
// warning naming the `tnm export ... --resolution R` command to run.
bool export_store_output(const std::filesystem::path& store, const std::string& format, std::size_t level,
                         const std::filesystem::path& out);

// File extension of a format's default output name ("xml" for landxml, "tif" for
// geotiff, the format itself otherwise).
std::string store_export_extension(const std::string& format);

// ConfigError for an unknown format, a missing --resolution for geotiff, an AOI that
// meets no tile or leaves no surface (for a mesh format); otherwise as extract_level and
// the writers.
StoreExportReport export_store(const StoreExport& request);

}  // namespace tnm
