#pragma once
// Level hierarchy by topology-preserving half-edge collapse with a certified vertical
// error (DESIGN.md section 4).
#include <span>
#include <vector>

#include "config/job_config.hpp"
#include "decimate/decimator.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct LevelStats {
  double tolerance = 0;  // certified vertical tolerance of the level (m)
  std::size_t vertices = 0, triangles = 0;
  std::size_t collapses = 0;  // collapses that made it from the next finer level
  double seconds = 0;         // wall time to build it (collapses, flips, compaction)
};

// model has exactly one level (the finest, from construction). Adds the coarser levels
// for levels.tolerances (or levels.target_percent), so model.levels[0] is the coarsest
// and model.levels.back() the finest, and reorders the points so that each level's
// vertices are a prefix of the PointStore (points.level_sizes()), in input order within
// each level's group (decimation itself runs in Morton order). With a post lattice
// (model.lattice, a raster's; cleared here) the first level starts from the bulk
// coarsening of the plain grid (decimate/lattice_start.hpp) and the collapses go on
// from there. Every point of the
// finest level is a sample: at level k each lies within ε_k vertically of the surface.
// Vertices with kPointNode / kPointCorner / kPointLocked flags are never removed.
// Level::tolerance is ε_k (with target_percent: the max error reached, non-decreasing),
// Level::horizontal δ_k (levels.horizontal, else 4 ε_k; with target_percent and no
// horizontal: the largest link offset reached), Level::max_error and Level::rmse the max
// and root mean square error over all samples from the decimator's bookkeeping. Returns
// one LevelStats per built level, in model.levels order (stats[k] describes levels[k],
// k < N). Throws ConfigError for
// inconsistent levels (both kinds given, decreasing tolerances, wrong lengths) and
// RuntimeError if the model does not hold exactly one level. With no levels at all the
// model keeps its finest level alone (level_sizes = {size}).
//
// remove_at (empty, or one entry per point): a vertex with remove_at[v] = s != kNone is
// kept from ordinary collapses and removed at the start of built step s (0 = the first
// level coarser than the finest, i.e. levels.tolerances[0]) by a collapse along the
// outline (Decimator::run_level's `force`): a tile's border vertices that the border's
// keep-set drops. One that cannot be removed within that level's tolerance stays in
// every coarser level, and its position is appended to *vetoed (if given): the caller
// must then keep it in every tile sharing it (docs/tiling.md).
//
// checkpoint (optional): what the first built level (the most work by far) left, keyed
// by a hash of everything it reads: the points, the finest mesh and chains, the locks,
// the removals scheduled at step 0 and that level's tolerances. If checkpoint->key
// matches, the first level is taken from it instead of being built (the result is
// identical, byte for byte); otherwise it is built and *checkpoint replaced. A tile
// built again because a neighbour vetoed a removal at a coarser level resumes there.
struct LevelCheckpoint {
  std::uint64_t key = 0;  // 0: empty
  DecimatorState state;
  double max_error = 0, rmse = 0, max_link_offset = 0;
  std::uint64_t collapses = 0, flips = 0;
  std::vector<VertexId> vetoed;  // step 0's vetoed removals (Morton ids)
  bool resumed = false;          // set by build_levels: the first level came from here
  friend bool operator==(const LevelCheckpoint&, const LevelCheckpoint&) = default;
};

std::vector<LevelStats> build_levels(TNModel& model, const LevelsSection& levels,
                                     std::span<const std::uint32_t> remove_at = {},
                                     std::vector<Vec3>* vetoed = nullptr,
                                     LevelCheckpoint* checkpoint = nullptr);

}  // namespace tnm
