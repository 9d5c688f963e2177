#include "io/input_shape.hpp"

#include <cpl_vsi.h>
#include <fmt/format.h>

#include <map>
#include <mutex>

#include "io/crs.hpp"

namespace tnm::io_detail {
namespace {

std::shared_ptr<const InputShape> compute(const std::string& path, const std::string& working_wkt,
                                          OpenedTerrain& o) {
  const TerrainInput& in = o.input;
  auto shape = std::make_shared<InputShape>();
  shape->raster = o.raster;
  if (o.raster) {
    shape->outline = raster_outline(*o.ds, in, path, working_wkt);
    const TerrainInfo info = inspect_raster(*o.ds, in, path);
    // apply_bounds densifies the box edges (21 points each); adding every transformed
    // edge post makes sure no edge post falls outside (the posts' extremes are on the
    // edges for the smooth, locally invertible maps between CRSs).
    shape->extent = Transform(info.crs_wkt, working_wkt, path).apply_bounds(info.extent, path + ": extent");
  } else {
    shape->points = scan_points(*o.ds, in, path, working_wkt);
    shape->outline = std::move(shape->points.hull);
    shape->points.hull.clear();
    // The pass also learnt what inspect_terrain would make another pass for.
    const std::string key = input_cache_key(in, path, "");
    if (!cached_inspection(key))
      cache_inspection(key, points_info(*o.ds, in, path, shape->points.features, shape->points.layer_extent));
  }
  for (const Vec2& p : shape->outline) shape->extent.expand(p.x, p.y);
  return shape;
}

}  // namespace

std::string input_cache_key(const TerrainInput& in, const std::string& path, const std::string& working_wkt) {
  VSIStatBufL st{};
  const bool stat_ok = VSIStatL(path.c_str(), &st) == 0;
  return fmt::format("{}\x1f{}\x1f{}\x1f{}\x1f{}\x1f{}\x1f{}\x1f{}\x1f{}", path, stat_ok ? st.st_size : -1,
                     stat_ok ? static_cast<long long>(st.st_mtime) : -1, in.kind, in.layer, in.band, in.crs,
                     in.z_field, working_wkt);
}

namespace {
std::mutex inspection_mutex;
std::map<std::string, TerrainInfo> inspections;
// One slot per key, so that concurrent first calls compute it once and wait.
struct Slot {
  std::mutex mutex;
  std::shared_ptr<const InputShape> value;
};
std::mutex cache_mutex;
std::map<std::string, std::shared_ptr<Slot>> shape_cache;
}  // namespace

std::optional<TerrainInfo> cached_inspection(const std::string& key) {
  const std::lock_guard lock(inspection_mutex);
  const auto it = inspections.find(key);
  if (it == inspections.end()) return std::nullopt;
  return it->second;
}

void cache_inspection(const std::string& key, const TerrainInfo& info) {
  const std::lock_guard lock(inspection_mutex);
  inspections.emplace(key, info);
}

std::shared_ptr<const InputShape> input_shape(const TerrainInput& in, const std::string& path,
                                              const std::string& working_wkt, OpenedTerrain& opened) {
  const std::string key = input_cache_key(in, path, working_wkt);
  std::shared_ptr<Slot> slot;
  {
    const std::lock_guard lock(cache_mutex);
    auto& s = shape_cache[key];
    if (!s) s = std::make_shared<Slot>();
    slot = s;
  }
  const std::lock_guard lock(slot->mutex);
  if (!slot->value) slot->value = compute(path, working_wkt, opened);
  return slot->value;
}

std::shared_ptr<const InputShape> cached_input_shape(const TerrainInput& in, const std::string& path,
                                                     const std::string& working_wkt) {
  const std::string key = input_cache_key(in, path, working_wkt);
  std::shared_ptr<Slot> slot;
  {
    const std::lock_guard lock(cache_mutex);
    const auto it = shape_cache.find(key);
    if (it == shape_cache.end()) return nullptr;
    slot = it->second;
  }
  const std::lock_guard lock(slot->mutex);
  return slot->value;
}

}  // namespace tnm::io_detail
