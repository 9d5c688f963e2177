#pragma once
// JobConfig: the one configuration struct of a job. Every default lives here, with one
// comment per field giving its meaning and units. configs/README.md documents the YAML
// schema that maps onto it; config/load_config.cpp is the only parser.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/curve_network.hpp"

namespace tnm {

struct JobSection {
  std::string name = "job";                 // job name, used in logs and the manifest
  std::filesystem::path output = "out/job"; // store directory (relative to the config file)
  int threads = 0;                          // worker threads; 0 = all cores
  std::uint64_t memory_limit = 0;           // bytes a tile may use; 0 = no limit
};

struct TerrainInput {
  std::filesystem::path path;       // raster (GeoTIFF, any GDAL raster) or points (CSV/GPKG/LAS via GDAL)
  std::string kind = "auto";        // auto | raster | points
  std::string layer;                // for point vectors: layer name ("" = first layer)
  int band = 1;                     // raster band
  std::optional<double> nodata;     // overrides the raster's nodata value
  std::string z_field;              // for points without Z geometry: attribute with the height
  std::string crs;                  // overrides the input's CRS ("" = as stored)
};

enum class ZSource : std::uint8_t { geometry, attribute, sample };

struct NetworkInput {
  std::string name;                 // network name, unique ("rivers")
  std::filesystem::path path;       // any OGR vector source
  std::string layer;                // layer name ("" = first layer)
  NetworkClass cls = NetworkClass::other;  // river | lake | road | rail | coast | other
  ZSource z = ZSource::sample;      // where heights come from
  std::string z_field;              // attribute holding z (z: attribute)
  std::string where;                // optional OGR attribute filter (SQL WHERE clause)
  std::string crs;                  // overrides the layer's CRS ("" = as stored)
};

struct TilingSection {
  double tile_size = 0;   // tile edge (working CRS units, metres); 0 = one tile for the domain
  double halo = 0;        // extra margin read around a tile (metres)
};

struct LevelsSection {
  std::vector<double> tolerances;   // vertical ε_{N-1} .. ε_0, fine to coarse, metres, increasing
  std::vector<double> horizontal;   // horizontal δ_k per tolerance (metres); empty = 4 × tolerance
  std::vector<double> target_percent;  // alternative: vertex share of the finest level per level (%)
};

enum class MonotoneRule : std::uint8_t { off, report, fix };
enum class FlowDirection : std::uint8_t { digitized, auto_detect };

struct RulesSection {
  double snap = 0.5;                // terrain samples closer than this to a network are dropped (m)
  bool lakes_drop_interior = false; // remove (true) or flatten (false) samples inside lakes
  MonotoneRule rivers_monotone = MonotoneRule::fix;  // river profiles: off | report | fix
  FlowDirection rivers_flow = FlowDirection::auto_detect;  // downstream = digitized order, or auto (higher end first)
  std::vector<std::pair<NetworkClass, NetworkClass>> bridges;  // (upper, lower) class pairs
  std::string on_bad_feature = "fail";  // fail | skip
  std::string on_bad_sample = "skip";   // fail | skip
  // Heights outside [outlier_min_z, outlier_max_z] (m) are bad: terrain samples follow
  // on_bad_sample, network heights from geometry or attributes on_bad_feature.
  // Default: the Earth's range (-10 935 m .. 8 849 m) with a margin, which catches
  // undeclared nodata such as -32768 or 3.4e38. rules.outliers: off disables the check.
  bool outliers = true;
  double outlier_min_z = -11000;
  double outlier_max_z = 9000;
};

struct OutputSpec {
  std::string format;               // ply | obj | gpkg | glb | landxml | geotiff | geojson | tiles3d
  std::optional<int> level;         // level to export (default: 0, the coarsest)
  std::filesystem::path path;       // default: <output>/exports/<level>.<ext>
};

struct JobConfig {
  std::filesystem::path file;       // the config file this came from
  JobSection job;
  std::string crs = "auto";         // working CRS: auto (UTM/UPS zone of the centre) or EPSG:n / WKT / PROJ
  std::vector<TerrainInput> terrain;
  std::vector<NetworkInput> networks;
  TilingSection tiling;
  LevelsSection levels;
  RulesSection rules;
  std::vector<OutputSpec> outputs;

  // Number of levels: tolerances (or target_percent) + 1 for the finest level.
  std::size_t num_levels() const {
    return 1 + std::max(levels.tolerances.size(), levels.target_percent.size());
  }
};

}  // namespace tnm
