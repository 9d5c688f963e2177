#include "export/reproject.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <memory>
#include <mutex>

#include "core/error.hpp"
#include "io/crs.hpp"

namespace tnm {
namespace {

// Transforms n points in place through gather / scatter callbacks, in batches.
template <class Get, class Set>
void transform_points(const Transform& t, std::size_t n, Get get, Set set) {
  constexpr std::size_t kBatch = 1 << 14;
  std::vector<double> xs, ys;
  for (std::size_t at = 0; at < n; at += kBatch) {
    const std::size_t m = std::min(kBatch, n - at);
    xs.resize(m);
    ys.resize(m);
    for (std::size_t i = 0; i < m; ++i) get(at + i, xs[i], ys[i]);
    t.apply(xs, ys, "export: reprojecting to the target CRS");
    for (std::size_t i = 0; i < m; ++i) set(at + i, xs[i], ys[i]);
  }
}

}  // namespace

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
  json += ",\"crs\":{\"type\":\"name\",\"properties\":{\"name\":\"urn:ogc:def:crs:EPSG::" + epsg.substr(5) +
          "\"}}";
}

void reproject(LevelExtract& x, const std::string& target_wkt) {
  if (x.crs_wkt.empty()) throw RuntimeError("export: the store has no CRS to reproject from");
  if (same_crs(x.crs_wkt, target_wkt)) {
    x.crs_wkt = target_wkt;
    return;
  }
  const Transform t(x.crs_wkt, target_wkt, "export");
  auto& vs = x.surface.vertices;
  transform_points(
      t, vs.size(),
      [&](std::size_t i, double& a, double& b) {
        a = vs[i].x;
        b = vs[i].y;
      },
      [&](std::size_t i, double a, double b) {
        vs[i].x = a;
        vs[i].y = b;
      });
  // Link points, node positions and bridges in one sequence each (few calls into PROJ).
  std::vector<Vec3*> pts;
  for (auto& net : x.networks) {
    for (auto& link : net.links)
      for (auto& p : link.points) pts.push_back(&p);
    for (auto& node : net.nodes)
      if (node.has_position) pts.push_back(&node.position);
  }
  transform_points(
      t, pts.size(),
      [&](std::size_t i, double& a, double& b) {
        a = pts[i]->x;
        b = pts[i]->y;
      },
      [&](std::size_t i, double a, double b) {
        pts[i]->x = a;
        pts[i]->y = b;
      });
  std::vector<Vec2*> br;
  for (auto& b : x.bridges)
    if (b.has_position) br.push_back(&b.xy);
  transform_points(
      t, br.size(),
      [&](std::size_t i, double& a, double& b) {
        a = br[i]->x;
        b = br[i]->y;
      },
      [&](std::size_t i, double a, double b) {
        *br[i] = {a, b};
      });
  x.crs_wkt = target_wkt;
}

}  // namespace tnm
