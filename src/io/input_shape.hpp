#pragma once
// Internal: what the tiled-job readers need of a whole terrain input (its outline
// and extent in the working CRS, and for points what one streaming pass learns),
// computed once per input and working CRS and shared by every window read of the
// process. Tile windows are read concurrently; without this each would redo a pass
// over a whole point cloud just to learn the outline networks are clipped to.
#include <memory>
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

// Cached by (path, size and modification time (seconds) of the file, the TerrainInput fields
// that matter, working CRS); thread-safe. `opened` is used on a miss. Errors are not
// cached: a failing input fails again on the next call.
std::shared_ptr<const InputShape> input_shape(const TerrainInput& in, const std::string& path,
                                              const std::string& working_wkt, OpenedTerrain& opened);

}  // namespace tnm::io_detail
