#pragma once
// Internal helpers of io/: GDAL start-up, error capture, dataset opening and SRS
// parsing. Not part of the module's API (GDAL types stay inside io/).
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <filesystem>
#include <string>
#include <vector>

namespace tnm::io_detail {

// Registers the GDAL drivers once (thread-safe).
void ensure_gdal();

// While alive, GDAL errors and warnings of this thread are not printed but kept:
// message() returns the last one so that our typed errors can quote it.
class GdalErrorCapture {
 public:
  GdalErrorCapture();
  ~GdalErrorCapture();
  GdalErrorCapture(const GdalErrorCapture&) = delete;
  GdalErrorCapture& operator=(const GdalErrorCapture&) = delete;
  // "" when GDAL reported nothing; else ": <message>" ready to append.
  std::string suffix() const;
};

// base_dir / path for a relative path; GDAL virtual paths (/vsi..., "DRIVER:...")
// are passed through unchanged.
std::string resolve_path(const std::filesystem::path& path, const std::filesystem::path& base_dir);
// Throws InputError "<path>: file not found" unless path exists (virtual paths skip
// the check).
void require_exists(const std::string& path);

// Parses a CRS given as WKT (or anything SetFromUserInput takes) into an SRS with
// traditional GIS axis order. Throws InputError naming `what` if it cannot.
OGRSpatialReference parse_srs(const std::string& wkt, const std::string& what);
// Whether a dataset or layer SRS is a real CRS: not null, not empty and not one of
// GeoPackage's placeholders for "none" (srs_id 0 / -1: "Undefined geographic SRS",
// "Undefined Cartesian SRS").
bool has_crs(const OGRSpatialReference* srs);

// WKT2_2019 of an SRS.
std::string to_wkt2(const OGRSpatialReference& srs);

// Layer by name ("" = the first layer); throws InputError listing the layers.
OGRLayer* find_layer(GDALDataset& ds, const std::string& path, const std::string& layer);

// OGR geometry type name without GDAL's capitals ("LineString", "Point").
std::string geometry_type_name(OGRwkbGeometryType t);

}  // namespace tnm::io_detail
