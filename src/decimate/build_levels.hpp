#pragma once
// Level hierarchy by topology-preserving half-edge collapse with a certified vertical
// error (DESIGN.md section 4).
#include "config/job_config.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct LevelStats {
  double tolerance = 0;
  std::size_t vertices = 0, triangles = 0;
  std::size_t collapses = 0;
  double seconds = 0;
};

// model has exactly one level (the finest, from construction). Adds the coarser levels
// for levels.tolerances (or levels.target_percent), so model.levels[0] is the coarsest
// and model.levels.back() the finest, and reorders the points so that each level's
// vertices are a prefix of the PointStore (points.level_sizes()). Every point of the
// finest level is a sample: at level k each lies within ε_k vertically of the surface.
// Vertices with kPointNode / kPointCorner / kPointLocked flags are never removed.
std::vector<LevelStats> build_levels(TNModel& model, const LevelsSection& levels);

}  // namespace tnm
