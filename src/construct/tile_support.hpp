#pragma once
// Construction support for tiled jobs (/work/brief/TILING.md, DESIGN.md section 1):
// network heights resolved once over whole features before tiling, lake levels for
// the border pre-pass, and the finest vertices of a border line.
#include <functional>
#include <memory>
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
// Afterwards no z is NaN. Counts and warnings go to report (may be null).
// Details: the sampler is called at most once, with the NaN vertices of non-lake parts
// and every vertex of lakes without any z, in network, fid, part, vertex order. River
// links are the river parts split where a vertex (exact coordinates) appears on two or
// more parts of any network; a vertex shared with a lake takes the lake level and is
// pinned, like lake-interior river vertices. Bridges are not known here (no crossings
// with other classes are computed), so nothing else is pinned. Throws RuntimeError if the sampler leaves
// a NaN.
// River junctions: where two river parts cross between their vertices, or a vertex of
// one lies on the other's segment, the point is inserted into both (one point where
// several rivers meet; its z what the triangulation gives a vertex a part passes
// through), so the river fix sees the junction the tiles will make, on a tile border
// line too. Likewise where a network crosses a lake's shore between their vertices
// (once the levels are resolved): the point goes into the network and the shore ring at
// the lake's level (pinned for a river), as a tile's triangulation makes it; it is never
// sampled, so it never alters a level. Classes bridged over lakes (rules.bridges) keep
// their own heights there. With monotone: fix, a rise the fix must leave (into a pinned
// height above a pin upstream) becomes a step: a vertex 1 cm before the higher pin at
// the height before, so that points interpolated on the segment later (border
// crossings, bridges) stay below the rise instead of each taking a share of it.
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
// horizontal one y == a.y exactly. Fewer than 3 non-collinear samples: empty.
// Deterministic in the sample set (not its order); of exact duplicate samples the
// first in (x, y, index) order is used; of results at one position the sample wins
// over an edge crossing. Throws RuntimeError if a-b is not axis-aligned.
std::vector<Vec3> line_vertices(std::span<const Vec3> samples, Vec2 a, Vec2 b, double snap_eps);

}  // namespace tnm
