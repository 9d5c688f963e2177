#pragma once
// Small GDAL/OGR inputs written by the io tests into a temporary directory (never
// committed), and the paths of the shared real data.
#include <ogr_core.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/job_config.hpp"

namespace tnm::test {

// Inputs as a config would give them (designated initializers would trip
// -Wmissing-field-initializers); `edit` sets any other field.
inline TerrainInput terrain(const std::string& path, const std::string& layer = "",
                            void (*edit)(TerrainInput&) = nullptr) {
  TerrainInput in;
  in.path = path;
  in.layer = layer;
  if (edit) edit(in);
  return in;
}

inline NetworkInput network(const std::string& name, const std::string& path, const std::string& layer,
                            NetworkClass cls) {
  NetworkInput in;
  in.name = name;
  in.path = path;
  in.layer = layer;
  in.cls = cls;
  return in;
}

inline std::string shared(const std::string& name) { return std::string(TNM_SHARED_DATA) + "/" + name; }

// A fresh directory under the system temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// WKT of an EPSG code (GDAL), for writing test files.
std::string epsg_wkt(int code);

// A one-band Float64 GeoTIFF; values row-major (row 0 first); srs_wkt "" = no CRS.
void write_geotiff(const std::string& path, int cols, int rows, const std::vector<double>& values,
                   const double geotransform[6], const std::string& srs_wkt,
                   std::optional<double> nodata = std::nullopt);

struct TestFeature {
  std::string wkt;                  // geometry as WKT ("" = none)
  std::vector<std::string> values;  // one per field; "" = null
};

struct TestField {
  std::string name;
  enum class Type { integer, real, string } type = Type::string;
};

// A vector layer (driver from the extension: .gpkg, .geojson, .csv, .shp) with
// features in the given order (fids 1, 2, ...).
void write_layer(const std::string& path, const std::string& layer, const std::string& srs_wkt,
                 OGRwkbGeometryType geometry_type, const std::vector<TestField>& fields,
                 const std::vector<TestFeature>& features);

}  // namespace tnm::test
