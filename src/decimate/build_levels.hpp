#pragma once
// Level hierarchy by topology-preserving half-edge collapse with a certified vertical
// error (DESIGN.md section 4).
#include "config/job_config.hpp"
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
// vertices are a prefix of the PointStore (points.level_sizes()). Every point of the
// finest level is a sample: at level k each lies within ε_k vertically of the surface.
// Vertices with kPointNode / kPointCorner / kPointLocked flags are never removed.
// Level::tolerance is ε_k (with target_percent: the max error reached, non-decreasing),
// Level::horizontal δ_k (levels.horizontal, else 4 ε_k; with target_percent and no
// horizontal: the largest link offset reached), Level::max_error the max error over all
// samples from the decimator's bookkeeping. Returns one LevelStats per built level, in
// model.levels order (stats[k] describes levels[k], k < N). Throws ConfigError for
// inconsistent levels (both kinds given, decreasing tolerances, wrong lengths) and
// RuntimeError if the model does not hold exactly one level. With no levels at all the
// model keeps its finest level alone (level_sizes = {size}).
std::vector<LevelStats> build_levels(TNModel& model, const LevelsSection& levels);

}  // namespace tnm
