#pragma once
// Internal: what the tiled-job readers need of a whole terrain input (its outline
// and extent in the working CRS, and for points what one streaming pass learns),
// computed once per input and working CRS and shared by every window read of the
// process. Tile windows are read concurrently; without this each would redo a pass
// over a whole point cloud just to learn the outline networks are clipped to.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/terrain_readers.hpp"

namespace tnm::io_detail {

struct InputShape {
  bool raster = false;
  std::vector<Vec2> outline;  // read_terrain's TerrainSamples::domain, bit for bit
  Box2 extent;                // terrain_extent
  PointsSummary points;       // points only (its hull is moved into outline)
};

// The key of the per-process caches of an input: its path, the size and modification
// time (seconds) of the file, the TerrainInput fields that matter and working_wkt.
std::string input_cache_key(const TerrainInput& in, const std::string& path, const std::string& working_wkt);

// inspect_terrain's answer for a key of input_cache_key(in, path, ""), cached per
// process; scan_points learns it too. Thread-safe.
std::optional<TerrainInfo> cached_inspection(const std::string& key);
void cache_inspection(const std::string& key, const TerrainInfo& info);

// Cached by input_cache_key(in, path, working_wkt) of the input as configured;
// thread-safe. `opened` (open_terrain(in, path)) is read on a miss. Errors are not
// cached: a failing input fails again on the next call.
std::shared_ptr<const InputShape> input_shape(const TerrainInput& in, const std::string& path,
                                              const std::string& working_wkt, OpenedTerrain& opened);
// The cached shape, or null: without opening the file (a GeoPackage's open alone takes
// about 3 ms, and an indexed point layer's window needs nothing else).
std::shared_ptr<const InputShape> cached_input_shape(const TerrainInput& in, const std::string& path,
                                                     const std::string& working_wkt);

}  // namespace tnm::io_detail
