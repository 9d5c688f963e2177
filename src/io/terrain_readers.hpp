#pragma once
// Internal: the raster and point halves of inspect_terrain / read_terrain.
#include <string>

#include "config/job_config.hpp"
#include "io/gdal_support.hpp"
#include "io/readers.hpp"

namespace tnm::io_detail {

// A window of raster posts (cells): columns col0 .. col0+cols-1, rows row0 .. row0+rows-1.
struct RasterWindow {
  int col0 = 0, row0 = 0, cols = 0, rows = 0;
};

// The CRS of a terrain input as WKT2: TerrainInput::crs if set, else the file's
// (srs may be null); throws InputError "<path>: <kind> has no CRS ..." if neither.
std::string terrain_crs(const OGRSpatialReference* srs, const TerrainInput& in, const std::string& path,
                        const char* kind);

// WGS 84 lon/lat box of an extent in crs_wkt (empty when the CRS is local).
Box2 lonlat_box(const Box2& extent, const std::string& crs_wkt, const std::string& path);

TerrainInfo inspect_raster(GDALDataset& ds, const TerrainInput& in, const std::string& path);
TerrainSamples read_raster(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample);
// The posts of one window (tiles read windows; read_raster reads the whole raster).
TerrainSamples read_raster_window(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                                  const std::string& working_wkt, const std::string& on_bad_sample,
                                  const RasterWindow& window);

TerrainInfo inspect_points(GDALDataset& ds, const TerrainInput& in, const std::string& path);
TerrainSamples read_points(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample);

}  // namespace tnm::io_detail
