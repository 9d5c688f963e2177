#include "export/reproject.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <memory>
#include <mutex>

#include "core/error.hpp"

namespace tnm {
namespace {

OGRSpatialReference srs_from_wkt(const std::string& wkt, const std::string& what) {
  OGRSpatialReference s;
  if (wkt.empty() || s.importFromWkt(wkt.c_str()) != OGRERR_NONE)
    throw RuntimeError("export: " + what + " has no usable CRS");
  s.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return s;
}

// Transforms n points in place, in batches; RuntimeError for any failure.
class Transformer {
 public:
  Transformer(const std::string& from, const std::string& to) {
    OGRSpatialReference a = srs_from_wkt(from, "the store"), b = srs_from_wkt(to, "the target");
    ct_.reset(OGRCreateCoordinateTransformation(&a, &b));
    if (!ct_) throw RuntimeError("export: no coordinate transformation to the target CRS (" + std::string(CPLGetLastErrorMsg()) + ")");
  }
  template <class Get, class Set>
  void run(std::size_t n, Get get, Set set) {
    constexpr std::size_t kBatch = 1 << 14;
    for (std::size_t at = 0; at < n; at += kBatch) {
      const std::size_t m = std::min(kBatch, n - at);
      xs_.resize(m);
      ys_.resize(m);
      ok_.assign(m, 0);
      for (std::size_t i = 0; i < m; ++i) get(at + i, xs_[i], ys_[i]);
      if (!ct_->Transform(static_cast<int>(m), xs_.data(), ys_.data(), nullptr, ok_.data()))
        for (std::size_t i = 0; i < m; ++i)
          if (!ok_[i])
            throw RuntimeError("export: cannot reproject point " + std::to_string(at + i) + " to the target CRS");
      for (std::size_t i = 0; i < m; ++i) {
        if (!ok_[i])
          throw RuntimeError("export: cannot reproject point " + std::to_string(at + i) + " to the target CRS");
        set(at + i, xs_[i], ys_[i]);
      }
    }
  }

 private:
  std::unique_ptr<OGRCoordinateTransformation> ct_;
  std::vector<double> xs_, ys_;
  std::vector<int> ok_;
};

}  // namespace

std::string crs_to_wkt(const std::string& crs, const std::string& what) {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
  OGRSpatialReference s;
  if (crs.empty() || s.SetFromUserInput(crs.c_str()) != OGRERR_NONE)
    throw ConfigError(what + ": '" + crs + "' is not a CRS GDAL/PROJ knows (expected e.g. EPSG:4326)");
  char* w = nullptr;
  const char* opts[] = {"FORMAT=WKT2_2018", nullptr};
  s.exportToWkt(&w, opts);
  std::string out = w ? w : "";
  CPLFree(w);
  return out;
}

bool same_crs(const std::string& a, const std::string& b) {
  if (a == b) return true;
  OGRSpatialReference x, y;
  if (x.importFromWkt(a.c_str()) != OGRERR_NONE || y.importFromWkt(b.c_str()) != OGRERR_NONE) return false;
  return x.IsSame(&y);
}

std::string epsg_code_of(const std::string& wkt) {
  OGRSpatialReference s;
  if (wkt.empty() || s.importFromWkt(wkt.c_str()) != OGRERR_NONE) return {};
  s.AutoIdentifyEPSG();
  const char* auth = s.GetAuthorityName(nullptr);
  const char* code = s.GetAuthorityCode(nullptr);
  if (auth && code && std::string(auth) == "EPSG") return std::string("EPSG:") + code;
  return {};
}

void append_geojson_crs(std::string& json, const std::string& wkt) {
  const std::string epsg = epsg_code_of(wkt);
  if (epsg.empty() || epsg == "EPSG:4326") return;
  json += ",\"crs\":{\"type\":\"name\",\"properties\":{\"name\":\"urn:ogc:def:crs:EPSG::" + epsg.substr(5) + "\"}}";
}

void reproject(LevelExtract& x, const std::string& target_wkt) {
  if (same_crs(x.crs_wkt, target_wkt)) {
    x.crs_wkt = target_wkt;
    return;
  }
  Transformer t(x.crs_wkt, target_wkt);
  auto& vs = x.surface.vertices;
  t.run(vs.size(), [&](std::size_t i, double& a, double& b) { a = vs[i].x; b = vs[i].y; },
        [&](std::size_t i, double a, double b) { vs[i].x = a; vs[i].y = b; });
  for (auto& net : x.networks) {
    for (auto& link : net.links)
      t.run(link.points.size(), [&](std::size_t i, double& a, double& b) { a = link.points[i].x; b = link.points[i].y; },
            [&](std::size_t i, double a, double b) { link.points[i].x = a; link.points[i].y = b; });
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < net.nodes.size(); ++i)
      if (net.nodes[i].has_position) idx.push_back(i);
    t.run(idx.size(), [&](std::size_t i, double& a, double& b) { a = net.nodes[idx[i]].position.x; b = net.nodes[idx[i]].position.y; },
          [&](std::size_t i, double a, double b) { net.nodes[idx[i]].position.x = a; net.nodes[idx[i]].position.y = b; });
  }
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < x.bridges.size(); ++i)
    if (x.bridges[i].has_position) idx.push_back(i);
  t.run(idx.size(), [&](std::size_t i, double& a, double& b) { a = x.bridges[idx[i]].xy.x; b = x.bridges[idx[i]].xy.y; },
        [&](std::size_t i, double a, double b) { x.bridges[idx[i]].xy = {a, b}; });
  x.crs_wkt = target_wkt;
}

}  // namespace tnm
