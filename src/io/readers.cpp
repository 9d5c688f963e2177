#include "io/readers.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/crs.hpp"
#include "io/csv_points.hpp"
#include "io/input_shape.hpp"
#include "io/terrain_readers.hpp"

namespace tnm {
namespace io_detail {

std::string terrain_crs(const OGRSpatialReference* srs, const TerrainInput& in, const std::string& path,
                        const char* kind) {
  if (!in.crs.empty()) return resolve_crs(in.crs, path + ": crs");
  if (!has_crs(srs)) {
    throw InputError(
        fmt::format("{}: {} has no CRS (set terrain[i].crs or a georeferenced file)", path, kind));
  }
  return to_wkt2(*srs);
}

Box2 lonlat_box(const Box2& extent, const std::string& crs_wkt, const std::string& path) {
  if (is_local(crs_wkt) || extent.empty()) return Box2{};
  static const std::string wgs84 = resolve_crs("EPSG:4326", "EPSG:4326");
  return Transform(crs_wkt, wgs84, path).apply_bounds(extent, path + ": extent to lon/lat");
}

namespace {

bool looks_like_csv(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".csv" || ext == ".txt" || ext == ".tsv" || ext == ".xyz" || path.rfind("CSV:", 0) == 0;
}

}  // namespace

OpenedTerrain open_terrain(const TerrainInput& in, const std::string& path) {
  ensure_gdal();
  require_exists(path);
  if (in.kind != "auto" && in.kind != "raster" && in.kind != "points") {
    throw ConfigError(fmt::format("{}: kind: '{}' is not one of auto, raster, points", path, in.kind));
  }
  GdalErrorCapture errors;
  OpenedTerrain o;
  o.input = in;
  if (in.kind != "points") {
    o.ds.reset(GDALDataset::FromHandle(
        GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
    if (o.ds) {
      o.raster = true;
      return o;
    }
    if (in.kind == "raster") {
      throw InputError(fmt::format("{}: GDAL cannot read it as a raster{}", path, errors.suffix()));
    }
  }
  // Scattered points. For delimited text, name the coordinate columns (x, y, z; the
  // first three columns of a file without a header line, as ASCII "x y z" LiDAR
  // exports come) so that the driver builds point geometries. GDAL's CSV driver finds
  // the separator (comma, semicolon, tab or space) but takes a .txt, .tsv or .xyz
  // file only with its "CSV:" prefix.
  // Heights come from the z column as an attribute (z_field), not through the driver's
  // Z_POSSIBLE_NAMES: a z text that is not a number then is a bad sample that
  // rules.on_bad_sample skips or reports with its text, not a point without Z.
  const std::string x_names = std::string("X_POSSIBLE_NAMES=") + io_detail::kCsvXNames;
  const std::string y_names = std::string("Y_POSSIBLE_NAMES=") + io_detail::kCsvYNames;
  const char* csv_xy[] = {x_names.c_str(), y_names.c_str(), nullptr};
  const bool csv = looks_like_csv(path);
  const char* const* options = csv ? csv_xy : nullptr;
  const std::string open_path = csv && path.rfind("CSV:", 0) != 0 ? "CSV:" + path : path;
  CPLErrorReset();
  o.ds.reset(GDALDataset::FromHandle(
      GDALOpenEx(open_path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, options, nullptr)));
  if (!o.ds) {
    throw InputError(fmt::format("{}: GDAL cannot read it as {}{}", path,
                                 in.kind == "points" ? "a point vector" : "a raster or a vector",
                                 errors.suffix()));
  }
  if (csv && in.z_field.empty()) {
    OGRLayer* layer = in.layer.empty() ? o.ds->GetLayer(0) : o.ds->GetLayerByName(in.layer.c_str());
    if (layer) {
      OGRFeatureDefn& defn = *layer->GetLayerDefn();
      const bool headerless =
          defn.GetFieldCount() > 0 && std::string(defn.GetFieldDefn(0)->GetNameRef()) == "field_1";
      for (const char* name : {"z", "Z", headerless ? "field_3" : ""})
        if (*name && defn.GetFieldIndex(name) >= 0) {
          o.input.z_field = name;
          break;
        }
    }
  }
  return o;
}

std::optional<Box2> map_window(const Box2& window, const std::string& working_wkt,
                               const std::string& input_wkt, const std::string& what) {
  if (!(std::isfinite(window.min_x) && std::isfinite(window.min_y) && std::isfinite(window.max_x) &&
        std::isfinite(window.max_y))) {
    return std::nullopt;
  }
  return map_window(window, Transform(working_wkt, input_wkt, what), what);
}

std::optional<Box2> map_window(const Box2& window, const Transform& inverse, const std::string& what) {
  if (!(std::isfinite(window.min_x) && std::isfinite(window.min_y) && std::isfinite(window.max_x) &&
        std::isfinite(window.max_y))) {
    return std::nullopt;
  }
  Box2 b = window;
  if (!inverse.identity()) {
    try {
      b = inverse.apply_bounds(window, what + ": window");
    } catch (const InputError& e) {
      spdlog::debug("{} (reading the whole input for this window)", e.what());
      return std::nullopt;
    }
  }
  const double scale = std::max({std::abs(b.min_x), std::abs(b.max_x), std::abs(b.min_y), std::abs(b.max_y)});
  return b.inflated(0.01 * std::max(b.width(), b.height()) + 1e-9 * scale);
}

}  // namespace io_detail

TerrainInfo inspect_terrain(const TerrainInput& in, const std::filesystem::path& base_dir) {
  const std::string path = io_detail::resolve_path(in.path, base_dir);
  // A job inspects each input more than once (the working CRS, the plan), and a point
  // layer without a fast count and extent is a whole pass each time: cached per
  // process, as io_detail::input_shape is. Errors are not cached.
  io_detail::OpenedTerrain o = io_detail::open_terrain(in, path);  // reads a header at most
  const std::string key = io_detail::input_cache_key(o.input, path, "");
  if (auto info = io_detail::cached_inspection(key)) return *info;
  TerrainInfo info = o.raster ? io_detail::inspect_raster(*o.ds, o.input, path)
                              : io_detail::inspect_points(*o.ds, o.input, path);
  io_detail::cache_inspection(key, info);
  return info;
}

TerrainSamples read_terrain(const TerrainInput& in, const std::filesystem::path& base_dir,
                            const std::string& working_wkt, const std::string& on_bad_sample) {
  if (on_bad_sample != "fail" && on_bad_sample != "skip") {
    throw ConfigError(fmt::format("rules.on_bad_sample: '{}' is not one of fail, skip", on_bad_sample));
  }
  const std::string path = io_detail::resolve_path(in.path, base_dir);
  io_detail::OpenedTerrain o = io_detail::open_terrain(in, path);
  return o.raster ? io_detail::read_raster(*o.ds, o.input, path, working_wkt, on_bad_sample)
                  : io_detail::read_points(*o.ds, o.input, path, working_wkt, on_bad_sample);
}

}  // namespace tnm
