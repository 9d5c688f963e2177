#pragma once
// LevelSurface: one level's triangles as a compact indexed mesh, the form every mesh
// export (PLY, OBJ, the GeoPackage terrain layer) writes. level_surface builds it from
// one TNModel; merge_level (export/merge_level.hpp) builds it from several tiles,
// welding their identical border vertices, so the writers serve both.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

struct LevelSurface {
  int level = 0;                                        // the level's index (0 = coarsest)
  std::vector<Vec3> vertices;                           // used vertices, in PointStore order
  std::vector<std::array<std::uint32_t, 3>> triangles;  // CCW, indices into vertices
};

// Throws ConfigError if the model has no level `level`.
void check_export_level(const TNModel& model, std::size_t level);

// The vertices of model.levels[level] that its mesh uses, renumbered compactly in
// PointStore order (so a level's surface is the prefix-ordered subset of the points),
// and its triangles in mesh order (triangle i of the surface is mesh triangle i).
LevelSurface level_surface(const TNModel& model, std::size_t level);

// PLY binary_little_endian 1.0: vertex x y z (double), face vertex_indices
// (list uchar uint). Written atomically.
void write_ply(const LevelSurface& surface, const std::filesystem::path& out);
// Wavefront OBJ: "v x y z" (%.17g, round-trips every double), "f a b c" (1-based).
// Written atomically.
void write_obj(const LevelSurface& surface, const std::filesystem::path& out);

}  // namespace tnm
