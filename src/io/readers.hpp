#pragma once
// Input readers over GDAL/OGR. Every error names the file (and layer, feature id,
// key) and what was expected; data problems throw InputError (exit 3).
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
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
  // Raster: GDAL geotransform; the centre of post (c, r) is (gt0 + (c+.5) gt1 + (r+.5) gt2,
  // gt3 + (c+.5) gt4 + (r+.5) gt5) in crs_wkt. All zero for points.
  std::array<double, 6> geotransform{};
  // Raster: what turned the band's values into metres (its scale and offset, its
  // unit), naming the file; empty when they are heights in metres as stored.
  std::string height_note;
};

// Raster posts as an axis-aligned lattice in the working CRS (tile lines snap to it):
// post (i, j) counted from the south-west is at (x_first + i*dx, y_first + j*dy), up
// to the rounding of GDAL's geotransform arithmetic (exact when the geotransform
// terms and their multiples are exact doubles).
struct RasterLattice {
  double x_first = 0, y_first = 0;  // centre of the south-west post (working CRS)
  double dx = 0, dy = 0;            // post spacing along x and y (> 0)
  int cols = 0, rows = 0;           // posts along x and y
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

// The lattice of a raster whose CRS is the working CRS (same_crs) and whose
// geotransform has no rotation; nullopt for points, other CRSs or rotated grids.
// x_first, y_first are computed with read_terrain's post formula, bit for bit.
std::optional<RasterLattice> raster_lattice(const TerrainInfo& info, const std::string& working_wkt);

// The extent of the samples in the working CRS, without reading raster pixels: a
// raster's outer post centres through Transform::apply_bounds, widened to contain
// every transformed edge post (exact bbox of the posts when the CRS is the working
// CRS); for points the exact bbox of the transformed points (one streaming pass).
// Throws as read_terrain does for unreadable inputs.
Box2 terrain_extent(const TerrainInput& in, const std::filesystem::path& base_dir,
                    const std::string& working_wkt);

// The outline read_terrain puts in TerrainSamples::domain, bit for bit, without
// keeping the samples (rasters: no pixel is read; points: one streaming pass that
// keeps only the running hull). Cached per input and working CRS for the process.
std::vector<Vec2> terrain_outline(const TerrainInput& in, const std::filesystem::path& base_dir,
                                  const std::string& working_wkt);

// The domain networks are clipped to: one input's outline, or for several the convex
// hull of their outlines. Adjacent tiles of a mosaic, whose outlines run through their
// outer posts and so leave a strip one post wide between them, make one domain; a
// point cloud over part of a raster adds only what it covers beyond the raster. When
// the inputs cover less than 95 % of the hull (an L-shaped or gapped mosaic), a warning
// says so: networks over the gaps are kept, with heights from the samples around them
// (the network height sampler fails where a tile has none near them).
std::vector<Vec2> terrain_domain(const std::vector<TerrainInput>& inputs,
                                 const std::filesystem::path& base_dir, const std::string& working_wkt,
                                 std::vector<std::string>* warnings);

// The samples read_terrain would return whose working-CRS position lies in the closed
// box `window`, in read_terrain's relative order, coordinates and heights bit for bit.
// Reads only what the window needs (raster: one RasterIO of the posts around the
// window; points: an OGR spatial filter), so memory follows the window, not the input.
// Raster: grid_col0/grid_row0/grid_cols/grid_rows/post_index describe the sub-grid
// read (post_index kNone for posts outside the window or nodata; grid 0 x 0 when the
// window misses the raster). domain = the whole input's outline (terrain_outline), so
// networks clip identically in every tile. nodata_skipped / invalid_skipped /
// duplicates_skipped count only samples positioned in the window. An empty result is
// not an error. on_bad_sample "fail" throws for a bad sample in the window, and (points)
// for any feature without a usable position (it belongs to no window).
TerrainSamples read_terrain_window(const TerrainInput& in, const std::filesystem::path& base_dir,
                                   const std::string& working_wkt, const Box2& window,
                                   const std::string& on_bad_sample);

// read_terrain_window for many windows of one input, the input opened and its CRS set
// up once (about 1 ms a window otherwise): each read() returns what
// read_terrain_window would for that window. For many small windows (the network
// height sampler's); one per thread. Throws as read_terrain_window does (a bad
// on_bad_sample or an unreadable input at construction).
class TerrainWindowReader {
 public:
  TerrainWindowReader(const TerrainInput& in, const std::filesystem::path& base_dir,
                      const std::string& working_wkt, const std::string& on_bad_sample);
  ~TerrainWindowReader();
  TerrainWindowReader(const TerrainWindowReader&) = delete;
  TerrainWindowReader& operator=(const TerrainWindowReader&) = delete;
  TerrainSamples read(const Box2& window);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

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
