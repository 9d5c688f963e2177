#pragma once
// PointStore: every point of a tile once, in the working CRS (DESIGN.md section 2).
// Points are ordered so that the vertices of level k are the prefix [0, level_size(k)):
// level 0's points first, then the points level 1 adds, and so on (the paper's single
// sorted point array, which allows progressive transmission).
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry.hpp"
#include "core/ids.hpp"

namespace tnm {

// Per-point flags (bit set).
enum PointFlag : std::uint8_t {
  kPointTerrain = 1u << 0,  // a terrain sample (DEM post or scattered point)
  kPointNetwork = 1u << 1,  // lies on at least one network link
  kPointBorder = 1u << 2,   // on a tile border
  kPointCorner = 1u << 3,   // a tile corner
  kPointNode = 1u << 4,     // tied to a network node (never removed by decimation)
  kPointLake = 1u << 5,     // height set by a lake level (shore or interior)
  kPointLocked = 1u << 6,   // must survive to the coarsest level (e.g. border keep-set)
};

class PointStore {
 public:
  std::size_t size() const { return xyz_.size(); }
  bool empty() const { return xyz_.empty(); }

  VertexId add(const Vec3& p, std::uint8_t flags) {
    xyz_.push_back(p);
    flags_.push_back(flags);
    return static_cast<VertexId>(xyz_.size() - 1);
  }
  void reserve(std::size_t n) { xyz_.reserve(n); flags_.reserve(n); }
  // Takes over whole arrays (equal sizes): add() for each point, without the copy.
  void assign(std::vector<Vec3> xyz, std::vector<std::uint8_t> flags) {
    xyz_ = std::move(xyz);
    flags_ = std::move(flags);
  }

  const Vec3& operator[](VertexId v) const { return xyz_[v]; }
  Vec3& operator[](VertexId v) { return xyz_[v]; }
  std::uint8_t flags(VertexId v) const { return flags_[v]; }
  void set_flags(VertexId v, std::uint8_t f) { flags_[v] = f; }
  void add_flags(VertexId v, std::uint8_t f) { flags_[v] |= f; }

  std::span<const Vec3> points() const { return xyz_; }
  std::span<Vec3> points() { return xyz_; }
  std::span<const std::uint8_t> all_flags() const { return flags_; }

  // level_sizes()[k] = number of points of level k (0 = coarsest); non-decreasing,
  // the last entry equals size(). Empty until the hierarchy is built.
  const std::vector<std::uint32_t>& level_sizes() const { return level_sizes_; }
  void set_level_sizes(std::vector<std::uint32_t> s) { level_sizes_ = std::move(s); }

  // Reorders points: new index of old point i is new_of_old[i]. Must be a permutation.
  void permute(std::span<const VertexId> new_of_old);

  Box2 bounds() const;

 private:
  std::vector<Vec3> xyz_;
  std::vector<std::uint8_t> flags_;
  std::vector<std::uint32_t> level_sizes_;
};

}  // namespace tnm
