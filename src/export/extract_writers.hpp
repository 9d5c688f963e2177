#pragma once
// Writers of a LevelExtract (export/level_extract.hpp), one per format. Each writes
// atomically (a temporary name renamed over `out` when complete; a failure leaves any
// previous file unchanged) and throws RuntimeError naming `out` when writing fails.
// Coordinates are written in x.crs_wkt (reproject first for another CRS). The mesh
// formats take x.surface: write_ply / write_obj (export/level_surface.hpp).
#include <filesystem>

#include "export/level_extract.hpp"

namespace tnm {

// GeoPackage: layers "terrain", one per network, "nodes", "bridges", as exporters.hpp
// describes; a "tile" first column when x.tiled. Layer CRS: x.crs_wkt.
void write_gpkg(const LevelExtract& x, const std::filesystem::path& out);

// LandXML 1.2 (namespace http://www.landxml.org/schema/LandXML-1.2): Units (metric),
// CoordinateSystem (the CRS's WKT in ogcWktCode), Application, and one Surface
// ("level K") whose Definition (surfType TIN) holds Pnts (P id 1.. in x.surface order,
// text "northing easting elevation", i.e. y x z as LandXML orders them) and Faces (F,
// three point ids, counter-clockwise seen from above in x/y); Breaklines hold one
// Breakline (brkType "standard") per link part with a PntList3D (y x z ...), named
// "<network> <tile> <link_id>" (tile omitted for one model). The root's date and time
// are SOURCE_DATE_EPOCH's when set (reproducible files), else now (UTC).
void write_landxml(const LevelExtract& x, const std::filesystem::path& out);

struct GeoTiffOptions {
  double resolution = 0;  // pixel size in CRS units (> 0, required)
  // Pixels are written in strips of this many rows (a multiple of the 256 px block):
  // memory is one strip, never the whole raster.
  int strip_rows = 256;
};
// GeoTIFF (GDAL GTiff), one Float32 band: the surface re-rasterized at `resolution`.
// The grid is aligned to multiples of the resolution (like gdalwarp -tap) and covers
// the surface's bounds; a pixel's value is the surface at the pixel's centre, linear in
// the triangle that holds it (a centre on a shared edge or vertex takes the same value
// from either triangle up to rounding); pixels outside every triangle are nodata
// (-9999). CRS and geotransform are set; DEFLATE with the floating-point predictor;
// tiled (256 x 256) when wider or taller than 512 px; BigTIFF when needed.
// ConfigError for a resolution <= 0 or a raster over 2^31 pixels a side.
void write_geotiff(const LevelExtract& x, const GeoTiffOptions& opt, const std::filesystem::path& out);

// GeoJSON (RFC 7946 layout): one FeatureCollection of the networks only: a LineString
// feature per link part (properties network, tile when tiled, link_id, from_node,
// to_node, feature, part, then the input attributes: integer and real values as JSON
// numbers, strings as strings, empty as null; an attribute clashing with a fixed name
// gets a "_2" suffix) and a Point feature per node (network, tile, node_id, kind,
// own_z). Coordinates [x, y, z] as written: RFC 7946 wants WGS 84 longitude/latitude,
// so the CLI reprojects to EPSG:4326 unless --crs says otherwise; for any CRS other
// than EPSG:4326 a (pre-RFC, GDAL-read) "crs" member names it.
void write_geojson(const LevelExtract& x, const std::filesystem::path& out);

}  // namespace tnm
