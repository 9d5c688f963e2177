#pragma once
// Reprojection of a LevelExtract to another CRS through GDAL/PROJ
// (OGRCoordinateTransformation): x and y of every coordinate, z unchanged. Every point
// is transformed on its own, so points that were bit-identical stay bit-identical and
// a watertight surface stays watertight.
#include <string>

#include "export/level_extract.hpp"

namespace tnm {

// (CRS text -> WKT and CRS comparison: io/crs.hpp resolve_crs, same_crs.)

// "EPSG:n" when OGR identifies the CRS with an EPSG code, else "".
std::string epsg_code_of(const std::string& wkt);

// Appends a GeoJSON "crs" member (`,"crs":{...}`, the pre-RFC 7946 form GDAL reads)
// naming the CRS, unless it is EPSG:4326 (RFC 7946's only CRS) or has no EPSG code.
void append_geojson_crs(std::string& json, const std::string& wkt);

// Transforms x.surface, the links' points, the nodes' positions and the bridges' x, y
// from x.crs_wkt to `target_wkt` (a no-op when they are the same CRS) and sets
// x.crs_wkt. Axis order is x = easting / longitude, y = northing / latitude.
// RuntimeError if the extract has no CRS, InputError if a point cannot be transformed.
void reproject(LevelExtract& x, const std::string& target_wkt);

}  // namespace tnm
