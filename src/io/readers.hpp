#pragma once
// Input readers over GDAL/OGR. Every error names the file (and layer, feature id,
// key) and what was expected; data problems throw InputError (exit 3).
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "core/geometry.hpp"
#include "io/terrain_samples.hpp"
#include "io/vector_layer.hpp"

namespace tnm {

// What a terrain input is, without reading its samples.
struct TerrainInfo {
  std::string path;
  bool is_raster = false;
  std::string crs_wkt;      // the input's CRS (from the file or TerrainInput::crs)
  Box2 extent;              // in the input's CRS (raster: outer post centres)
  Box2 lonlat;              // extent in WGS 84 lon/lat (empty if the CRS is local)
  int cols = 0, rows = 0;   // raster size
  std::uint64_t count = 0;  // raster: cols*rows; points: feature count
};

// Opens a terrain input and describes it. Throws InputError for a missing file, a
// file GDAL cannot read, or no CRS (unless TerrainInput::crs is set).
TerrainInfo inspect_terrain(const TerrainInput& in, const std::filesystem::path& base_dir);

// Reads all samples of a terrain input, transformed to working_wkt. Raster: every
// post (cell centre) not equal to nodata; NaN/Inf skipped and counted, or InputError
// when on_bad_sample == "fail". Points: PointZ geometries (or z_field), duplicates
// with the same x,y dropped keeping the first. Throws InputError when no valid
// sample is left ("all nodata").
TerrainSamples read_terrain(const TerrainInput& in, const std::filesystem::path& base_dir,
                            const std::string& working_wkt, const std::string& on_bad_sample);

// Reads a network layer, transformed to working_wkt and clipped to the domain
// outline (working CRS). Lines become open parts, polygons one closed part per ring.
// z: geometry requires Z geometries; z: attribute reads z_field; z: sample leaves NaN.
// Throws InputError for a missing file or layer, a geometry type that does not fit
// the class (lake needs polygons or closed lines), an unclosed lake, or a missing
// z. Zero-length or self-intersecting links are errors when on_bad_feature ==
// "fail" (message names layer and fid) and are skipped (warning) otherwise.
VectorLayer read_network(const NetworkInput& in, const std::filesystem::path& base_dir,
                         const std::string& working_wkt, const std::vector<Vec2>& domain,
                         const std::string& on_bad_feature, std::vector<std::string>* warnings);

}  // namespace tnm
