#include "io/gdal_support.hpp"

#include <fmt/format.h>

#include <mutex>

#include "core/error.hpp"
#include "core/log.hpp"

namespace tnm::io_detail {
namespace {

// Keeps the last error in GDAL's per-thread state (CPLGetLastErrorMsg) and logs
// warnings at debug level instead of printing them on stderr.
void CPL_STDCALL capture_handler(CPLErr cls, CPLErrorNum, const char* msg) {
  if (cls == CE_Debug) return;
  spdlog::debug("GDAL: {}", msg ? msg : "");
}

bool is_virtual(const std::string& p) {
  return p.rfind("/vsi", 0) == 0 ||
         (p.find(':') != std::string::npos && p.find(':') > 1 && p.find('/') > p.find(':'));
}

}  // namespace

void ensure_gdal() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

GdalErrorCapture::GdalErrorCapture() {
  CPLPushErrorHandler(capture_handler);
  CPLErrorReset();
}

GdalErrorCapture::~GdalErrorCapture() { CPLPopErrorHandler(); }

std::string GdalErrorCapture::suffix() const {
  const char* msg = CPLGetLastErrorMsg();
  if (msg == nullptr || *msg == '\0') return "";
  return std::string(": ") + msg;
}

std::string resolve_path(const std::filesystem::path& path, const std::filesystem::path& base_dir) {
  const std::string s = path.string();
  if (path.is_absolute() || base_dir.empty() || is_virtual(s)) return s;
  return (base_dir / path).lexically_normal().string();
}

void require_exists(const std::string& path) {
  if (is_virtual(path)) return;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("{}: file not found", path));
}

OGRSpatialReference parse_srs(const std::string& wkt, const std::string& what) {
  ensure_gdal();
  GdalErrorCapture errors;
  OGRSpatialReference srs;
  const char* options[] = {"ALLOW_NETWORK_ACCESS=NO", nullptr};
  if (wkt.empty() || srs.SetFromUserInput(wkt.c_str(), options) != OGRERR_NONE) {
    throw InputError(
        fmt::format("{}: invalid CRS definition '{}'{}", what, wkt.substr(0, 80), errors.suffix()));
  }
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

bool has_crs(const OGRSpatialReference* srs) {
  if (srs == nullptr || srs->IsEmpty()) return false;
  const char* name = srs->GetName();
  return !(name && EQUALN(name, "Undefined ", 10) && srs->GetAuthorityName(nullptr) == nullptr);
}

std::string to_wkt2(const OGRSpatialReference& srs) {
  char* out = nullptr;
  const char* options[] = {"FORMAT=WKT2_2019", nullptr};
  GdalErrorCapture errors;
  if (srs.exportToWkt(&out, options) != OGRERR_NONE || out == nullptr) {
    CPLFree(out);
    throw InputError(fmt::format("CRS '{}' cannot be written as WKT2{}", srs.GetName() ? srs.GetName() : "?",
                                 errors.suffix()));
  }
  std::string s(out);
  CPLFree(out);
  return s;
}

OGRLayer* find_layer(GDALDataset& ds, const std::string& path, const std::string& layer) {
  if (ds.GetLayerCount() == 0) throw InputError(fmt::format("{}: has no vector layer", path));
  if (layer.empty()) return ds.GetLayer(0);
  if (OGRLayer* l = ds.GetLayerByName(layer.c_str())) return l;
  std::string names;
  for (int i = 0; i < ds.GetLayerCount(); ++i) {
    if (i) names += ", ";
    names += ds.GetLayer(i)->GetName();
  }
  throw InputError(fmt::format("{}: layer '{}' not found (layers: {})", path, layer, names));
}

std::string geometry_type_name(OGRwkbGeometryType t) {
  switch (wkbFlatten(t)) {
    case wkbPoint:
      return "Point";
    case wkbLineString:
      return "LineString";
    case wkbPolygon:
      return "Polygon";
    case wkbMultiPoint:
      return "MultiPoint";
    case wkbMultiLineString:
      return "MultiLineString";
    case wkbMultiPolygon:
      return "MultiPolygon";
    case wkbGeometryCollection:
      return "GeometryCollection";
    case wkbCircularString:
      return "CircularString";
    case wkbCompoundCurve:
      return "CompoundCurve";
    case wkbCurvePolygon:
      return "CurvePolygon";
    case wkbMultiCurve:
      return "MultiCurve";
    case wkbMultiSurface:
      return "MultiSurface";
    case wkbTIN:
      return "TIN";
    case wkbPolyhedralSurface:
      return "PolyhedralSurface";
    default:
      return OGRGeometryTypeToName(t);
  }
}

}  // namespace tnm::io_detail
