#pragma once
// Construction support for tiled jobs (/work/brief/TILING.md, DESIGN.md section 1):
// network heights resolved once over whole features before tiling, lake levels for
// the border pre-pass, and the finest vertices of a border line.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "construct/build_finest_level.hpp"
#include "core/geometry.hpp"
#include "model/tn_model.hpp"

namespace tnm {

// Terrain heights at query points (working CRS), one per query, deterministic.
using HeightSampler = std::function<std::vector<double>(std::span<const Vec2>)>;

// Resolves every network vertex's final z on whole features, before they are cut into
// tiles, so that every tile sees the same heights: NaN z sampled through `sampler`,
// one level per lake (its z, or the lowest sampled shore height) written to all its
// vertices, non-lake vertices inside a lake set to its level (rivers always, others
// where sampled), river profiles made non-increasing downstream per rules (same
// algorithm and report as build_finest_level, junctions found by exact coordinates).
// Afterwards no z is NaN. Counts and warnings go to report.
void prepare_network_heights(std::vector<NetworkData>& networks, const HeightSampler& sampler,
                             const RulesSection& rules, ConstructionReport* report);

// Point-in-lake over the (prepared) lake networks: the level of the lake that strictly
// contains p, or nullopt.
class LakeLevels {
 public:
  explicit LakeLevels(const std::vector<NetworkData>& networks);
  ~LakeLevels();
  LakeLevels(LakeLevels&&) noexcept;
  std::optional<double> level_at(Vec2 p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The finest vertices of the straight border segment a-b from the samples around it:
// the Delaunay triangulation of the samples, then every triangulation vertex within
// snap_eps of the segment's line and between its ends (moved exactly onto it) and every crossing of a
// triangulation edge with the segment (z interpolated along the edge), sorted from a
// to b, duplicates removed. Points on a vertical segment get x == a.x exactly, on a
// horizontal one y == a.y exactly. Fewer than 3 samples: empty.
std::vector<Vec3> line_vertices(std::span<const Vec3> samples, Vec2 a, Vec2 b, double snap_eps);

}  // namespace tnm
