#pragma once
// The `tnm export` options of area-of-interest, CRS, raster and graph exports, kept apart
// from commands.cpp so other export formats can be added there without conflicts.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tnm {

struct ExportAreaArgs {
  std::string aoi;       // --aoi minx,miny,maxx,maxy (store CRS, or --aoi-crs)
  std::string aoi_crs;   // --aoi-crs the CRS of --aoi
  std::string aoi_file;  // --aoi-file polygon file (reprojected to the store CRS)
  bool whole_triangles = false;
  std::string crs;        // --crs target CRS
  double resolution = 0;  // --resolution (geotiff)
  bool network_graph = false;
};

// "a,b,,c" -> {"a", "b", "c"} (the --networks list).
std::vector<std::string> split_names(const std::string& s);

struct Manifest;
// --level / --tolerance against the manifest's levels (0 = coarsest): the level asked
// for, or the coarsest whose certified ε <= tolerance. ConfigError when out of range,
// both or neither given (neither: the finest level if default_finest).
int resolve_level(const Manifest& m, std::optional<int> level, std::optional<double> tolerance,
                  bool default_finest);

// Adds --aoi, --aoi-file, --whole-triangles, --crs, --resolution, --network-graph.
void add_export_area_options(CLI::App& exp, ExportAreaArgs& a);

// Whether run_export_area handles this export: its formats, --network-graph, and glb
// when an AOI or --crs is given (glb without them stays with commands.cpp). ConfigError
// for tiles3d with any of these options (a tileset is every level, whole, in ECEF).
bool export_area_handles(const std::string& format, const ExportAreaArgs& a);

// Runs the export and prints one summary line ("exported level K ..."), with time and
// peak memory. `level` / `tolerance` as given on the command line; --network-graph
// defaults to the finest level when neither is given.
int run_export_area(const std::string& store, std::optional<int> level, std::optional<double> tolerance,
                    const std::string& format, const std::string& output, const std::string& networks,
                    const ExportAreaArgs& a, bool local = false, bool ellipsoidal = false);

}  // namespace tnm
