#include "gdal_fixtures.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>
#include <unistd.h>

#include <atomic>
#include <stdexcept>

namespace tnm::test {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("tnm_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string epsg_wkt(int code) {
  OGRSpatialReference s;
  if (s.importFromEPSG(code) != OGRERR_NONE) throw std::runtime_error("bad EPSG code");
  char* w = nullptr;
  s.exportToWkt(&w);
  std::string out(w);
  CPLFree(w);
  return out;
}

void write_geotiff(const std::string& path, int cols, int rows, const std::vector<double>& values,
                   const double geotransform[6], const std::string& srs_wkt, std::optional<double> nodata) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDatasetUniquePtr ds(drv->Create(path.c_str(), cols, rows, 1, GDT_Float64, nullptr));
  if (!ds) throw std::runtime_error("cannot create " + path);
  double gt[6];
  std::copy(geotransform, geotransform + 6, gt);
  ds->SetGeoTransform(gt);
  if (!srs_wkt.empty()) {
    OGRSpatialReference s;
    s.importFromWkt(srs_wkt.c_str());
    ds->SetSpatialRef(&s);
  }
  GDALRasterBand* b = ds->GetRasterBand(1);
  if (nodata) b->SetNoDataValue(*nodata);
  if (b->RasterIO(GF_Write, 0, 0, cols, rows, const_cast<double*>(values.data()), cols, rows, GDT_Float64, 0,
                  0, nullptr) != CE_None) {
    throw std::runtime_error("cannot write " + path);
  }
}

void write_layer(const std::string& path, const std::string& layer, const std::string& srs_wkt,
                 OGRwkbGeometryType geometry_type, const std::vector<TestField>& fields,
                 const std::vector<TestFeature>& features) {
  GDALAllRegister();
  const std::string ext = std::filesystem::path(path).extension().string();
  const char* name = ext == ".gpkg"      ? "GPKG"
                     : ext == ".geojson" ? "GeoJSON"
                     : ext == ".csv"     ? "CSV"
                                         : "ESRI Shapefile";
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName(name);
  GDALDatasetUniquePtr ds;
  if (std::filesystem::exists(path)) {
    ds.reset(GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_UPDATE));
  } else {
    ds.reset(drv->Create(path.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
  }
  if (!ds) throw std::runtime_error("cannot create " + path);
  OGRSpatialReference s;
  if (!srs_wkt.empty()) {
    s.importFromWkt(srs_wkt.c_str());
    s.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  }
  OGRLayer* l = ds->CreateLayer(layer.c_str(), srs_wkt.empty() ? nullptr : &s, geometry_type, nullptr);
  if (!l) throw std::runtime_error("cannot create layer " + layer);
  for (const TestField& f : fields) {
    OGRFieldDefn fd(f.name.c_str(), f.type == TestField::Type::integer ? OFTInteger
                                    : f.type == TestField::Type::real  ? OFTReal
                                                                       : OFTString);
    l->CreateField(&fd);
  }
  for (const TestFeature& tf : features) {
    OGRFeatureUniquePtr f(OGRFeature::CreateFeature(l->GetLayerDefn()));
    for (std::size_t i = 0; i < tf.values.size(); ++i) {
      if (tf.values[i].empty())
        f->SetFieldNull(static_cast<int>(i));
      else
        f->SetField(static_cast<int>(i), tf.values[i].c_str());
    }
    if (!tf.wkt.empty()) {
      OGRGeometry* g = nullptr;
      if (OGRGeometryFactory::createFromWkt(tf.wkt.c_str(), nullptr, &g) != OGRERR_NONE) {
        throw std::runtime_error("bad WKT " + tf.wkt);
      }
      f->SetGeometryDirectly(g);
    }
    if (l->CreateFeature(f.get()) != OGRERR_NONE) throw std::runtime_error("cannot write feature");
  }
}

}  // namespace tnm::test
