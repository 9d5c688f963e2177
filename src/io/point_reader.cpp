// Scattered terrain points from any OGR source (CSV, GeoPackage PointZ, ...), in
// file order, reprojected to the working CRS.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/terrain_readers.hpp"

namespace tnm::io_detail {
namespace {

std::string field_list(OGRFeatureDefn& defn) {
  std::string s;
  for (int i = 0; i < defn.GetFieldCount(); ++i) {
    if (i) s += ", ";
    s += defn.GetFieldDefn(i)->GetNameRef();
  }
  return s.empty() ? "none" : s;
}

int z_field_index(OGRLayer& layer, const TerrainInput& in, const std::string& where) {
  if (in.z_field.empty()) return -1;
  OGRFeatureDefn& defn = *layer.GetLayerDefn();
  const int i = defn.GetFieldIndex(in.z_field.c_str());
  if (i < 0) {
    throw InputError(
        fmt::format("{}: z_field '{}' not found (fields: {})", where, in.z_field, field_list(defn)));
  }
  return i;
}

}  // namespace

TerrainInfo inspect_points(GDALDataset& ds, const TerrainInput& in, const std::string& path) {
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  TerrainInfo info;
  info.path = path;
  info.crs_wkt = terrain_crs(layer->GetSpatialRef(), in, where, "layer");
  z_field_index(*layer, in, where);
  OGREnvelope env;
  GdalErrorCapture errors;
  if (layer->GetExtent(&env, TRUE) == OGRERR_NONE) {
    info.extent = Box2{env.MinX, env.MinY, env.MaxX, env.MaxY};
  }
  const GIntBig n = layer->GetFeatureCount(TRUE);
  info.count = n > 0 ? static_cast<std::uint64_t>(n) : 0;
  info.lonlat = lonlat_box(info.extent, info.crs_wkt, where);
  return info;
}

TerrainSamples read_points(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample) {
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  const std::string crs = terrain_crs(layer->GetSpatialRef(), in, where, "layer");
  const int zf = z_field_index(*layer, in, where);
  const bool fail = on_bad_sample == "fail";
  const Transform tr(crs, working_wkt, where);

  TerrainSamples s;
  std::vector<double> xs, ys, zs;
  if (const GIntBig n = layer->GetFeatureCount(FALSE); n > 0) {
    xs.reserve(n);
    ys.reserve(n);
    zs.reserve(n);
  }
  const auto bad = [&](GIntBig fid, const std::string& what) {
    if (fail) throw InputError(fmt::format("{} fid {}: {} (on_bad_sample: fail)", where, fid, what));
    ++s.invalid_skipped;
  };
  const auto add = [&](const OGRPoint& p, OGRFeature& f) {
    double z;
    if (zf >= 0) {
      if (!f.IsFieldSetAndNotNull(zf))
        return bad(f.GetFID(), fmt::format("z_field '{}' is null", in.z_field));
      z = f.GetFieldAsDouble(zf);
    } else {
      if (!p.Is3D()) {
        throw InputError(fmt::format(
            "{} fid {}: the point has no Z (set terrain[i].z_field to read heights from an attribute)", where,
            f.GetFID()));
      }
      z = p.getZ();
    }
    if (!std::isfinite(p.getX()) || !std::isfinite(p.getY())) return bad(f.GetFID(), "invalid x,y");
    if (!std::isfinite(z)) return bad(f.GetFID(), fmt::format("invalid height {}", z));
    xs.push_back(p.getX());
    ys.push_back(p.getY());
    zs.push_back(z);
  };

  {
    GdalErrorCapture errors;
    layer->ResetReading();
    for (const auto& f : *layer) {
      const OGRGeometry* g = f->GetGeometryRef();
      if (g == nullptr || g->IsEmpty()) {
        bad(f->GetFID(), "no geometry");
        continue;
      }
      switch (wkbFlatten(g->getGeometryType())) {
        case wkbPoint:
          add(*g->toPoint(), *f);
          break;
        case wkbMultiPoint:
          for (const OGRPoint* p : *g->toMultiPoint()) add(*p, *f);
          break;
        default:
          throw InputError(fmt::format("{} fid {}: geometry type {} is not a point", where, f->GetFID(),
                                       geometry_type_name(g->getGeometryType())));
      }
    }
    if (CPLGetLastErrorType() == CE_Failure) {
      throw InputError(fmt::format("{}: read error{}", where, errors.suffix()));
    }
  }
  if (xs.empty()) throw InputError(fmt::format("{}: no valid sample (no point with a valid height)", where));
  tr.apply(xs, ys, where);

  // Duplicate x,y (in the working CRS, where the triangulation needs them distinct):
  // keep the first in file order. Sorting indices keeps this O(n log n) and exact.
  std::vector<std::uint32_t> order(xs.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (xs[a] != xs[b]) return xs[a] < xs[b];
    if (ys[a] != ys[b]) return ys[a] < ys[b];
    return a < b;
  });
  std::vector<char> drop(xs.size(), 0);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::uint32_t a = order[k - 1], b = order[k];
    if (xs[a] == xs[b] && ys[a] == ys[b]) {
      drop[b] = 1;  // a precedes b in the file (ties sorted by index)
      ++s.duplicates_skipped;
    }
  }
  s.points.reserve(xs.size() - s.duplicates_skipped);
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (!drop[i]) s.points.push_back({xs[i], ys[i], zs[i]});

  s.domain = convex_hull(s.points);
  if (s.domain.size() < 3) {
    throw InputError(fmt::format("{}: the points span no area (fewer than 3 points not on one line)", where));
  }
  return s;
}

}  // namespace tnm::io_detail
