#pragma once
// Internal: the raster and point halves of inspect_terrain / read_terrain and of the
// tiled-job entry points (terrain_extent, terrain_outline, read_terrain_window).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "io/crs.hpp"
#include "io/gdal_support.hpp"
#include "io/readers.hpp"

namespace tnm::io_detail {

class PointIndex;

// A window of raster posts (cells): columns col0 .. col0+cols-1, rows row0 .. row0+rows-1.
struct RasterWindow {
  int col0 = 0, row0 = 0, cols = 0, rows = 0;
};

// A raster band's stored values as heights in metres: GDAL's scale and offset (height
// = value x scale + offset), then the band's unit (GetUnitType: feet, US survey feet,
// centimetres, ... to metres; none or metres: as is). note: what was applied, for the
// plan's warnings, naming the file ("" when nothing). Nodata is compared with the
// stored value, before scaling.
struct HeightScale {
  double scale = 1, offset = 0, to_metres = 1;
  std::string note;
  bool identity() const { return scale == 1 && offset == 0 && to_metres == 1; }
  double operator()(double value) const { return identity() ? value : (value * scale + offset) * to_metres; }
};
HeightScale height_scale(GDALRasterBand& band, const std::string& path);

// An opened terrain input (GDALOpenEx as raster, else as a point vector).
struct OpenedTerrain {
  GDALDatasetUniquePtr ds;
  bool raster = false;
  // The input as read: for delimited text without a z_field, z_field is its z column
  // (z, Z, or the third of a file without a header line) when it has one.
  TerrainInput input;
};
// Throws ConfigError for a bad kind, InputError for a missing or unreadable file.
OpenedTerrain open_terrain(const TerrainInput& in, const std::string& path);

// The CRS of a terrain input as WKT2: TerrainInput::crs if set, else the file's
// (srs may be null); throws InputError "<path>: <kind> has no CRS ..." if neither.
std::string terrain_crs(const OGRSpatialReference* srs, const TerrainInput& in, const std::string& path,
                        const char* kind);

// WGS 84 lon/lat box of an extent in crs_wkt (empty when the CRS is local).
Box2 lonlat_box(const Box2& extent, const std::string& crs_wkt, const std::string& path);

// A window of the working CRS mapped into an input's CRS (inverse transform, edges
// densified) and widened by 1% of its size plus 1e-9 of its coordinates, enough for
// the densification error; nullopt when it cannot be mapped (infinite, or outside
// the transform's domain): the caller then reads everything and filters.
std::optional<Box2> map_window(const Box2& window, const std::string& working_wkt,
                               const std::string& input_wkt, const std::string& what);
// The same with the inverse transform (working CRS to the input's) already made.
std::optional<Box2> map_window(const Box2& window, const Transform& inverse, const std::string& what);

TerrainInfo inspect_raster(GDALDataset& ds, const TerrainInput& in, const std::string& path);
TerrainSamples read_raster(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample);
// Every post of one pixel window (read_raster reads the whole raster with it). At least
// 2 x 2 posts; throws "no valid sample" when all are nodata.
TerrainSamples read_raster_window(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                                  const std::string& working_wkt, const std::string& on_bad_sample,
                                  const RasterWindow& window);
// read_raster's domain (the outer post centres, one vertex per edge post, transformed,
// counterclockwise) without reading pixels.
std::vector<Vec2> raster_outline(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                                 const std::string& working_wkt);
// read_raster's samples inside the closed box (working CRS); domain left empty.
TerrainSamples read_raster_box(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                               const std::string& working_wkt, const std::string& on_bad_sample,
                               const Box2& box);

// read_raster_box for many boxes of one dataset: the CRS, its transforms, the band and
// its nodata rule are set up once (about 1 ms a window otherwise, mostly PROJ). ds
// must outlive it; not for concurrent use.
class RasterBoxReader {
 public:
  RasterBoxReader(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                  const std::string& working_wkt);
  ~RasterBoxReader();
  RasterBoxReader(const RasterBoxReader&) = delete;
  RasterBoxReader& operator=(const RasterBoxReader&) = delete;
  TerrainSamples read(const Box2& box, const std::string& on_bad_sample) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What one streaming pass over a point layer learns (skip mode): the outline
// read_points would return, whether the unfiltered reading order is by increasing
// fid (then a spatially filtered read can be put back in file order by sorting on
// fid), and the first feature without a usable position.
struct PointsSummary {
  std::vector<Vec2> hull;
  bool fid_order = true;
  std::uint64_t unlocated_bad = 0;  // features without geometry or with a non-finite x, y
  std::string first_unlocated_bad;  // "<where> fid N: <what>"
  // The layer's points bucketed on disk, when it has no fast spatial filter.
  std::shared_ptr<const PointIndex> index;
  // inspect_points' count and extent (layer CRS), learnt in the same pass.
  std::uint64_t features = 0;
  Box2 layer_extent;
  std::string where;  // "<path>:<layer>", as errors name it
};

TerrainInfo inspect_points(GDALDataset& ds, const TerrainInput& in, const std::string& path);
// inspect_points with the count and extent already known (from scan_points).
TerrainInfo points_info(GDALDataset& ds, const TerrainInput& in, const std::string& path, std::uint64_t count,
                        const Box2& extent);
TerrainSamples read_points(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample);
// Throws read_points' errors for a layer with no valid sample or spanning no area.
PointsSummary scan_points(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                          const std::string& working_wkt);
// read_points_box from summary.index (not null), without the layer.
TerrainSamples read_indexed_points_box(const PointsSummary& summary, const std::string& on_bad_sample,
                                       const Box2& box);
// read_points' samples inside the closed box (working CRS); domain left empty.
TerrainSamples read_points_box(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                               const std::string& working_wkt, const std::string& on_bad_sample,
                               const Box2& box, const PointsSummary& summary);

}  // namespace tnm::io_detail
