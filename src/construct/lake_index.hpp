#pragma once
// Point-in-lake queries over many rings: even-odd rule per lake (a lake is one
// feature; its rings are its outline and islands), exact orientation, and a band index
// over y so a query tests only the ring edges that span its row.
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"
#include "core/ids.hpp"

namespace tnm {

struct LakeRing {
  std::vector<Vec2> points;  // closed implicitly (last connects to first)
  std::uint32_t lake = 0;    // lake id
};

class LakeIndex {
 public:
  explicit LakeIndex(const std::vector<LakeRing>& rings);

  bool empty() const { return edges_.empty(); }
  const Box2& bounds() const { return box_; }

  // The lake that strictly contains p (odd number of its ring edges right of p, p on
  // none of them), the smallest id if lakes overlap; kNone when outside every lake or
  // on a ring. The rings of lake `ignore` are left out (kNone: none).
  std::uint32_t lake_at(Vec2 p, std::uint32_t ignore = kNone) const;

 private:
  struct Edge {
    Vec2 a, b;
    std::uint32_t lake;
  };
  Box2 box_;
  double band_h_ = 1;
  int bands_ = 0;
  std::vector<std::uint32_t> band_start_;  // CSR over bands
  std::vector<Edge> edges_;                // each edge once per band it spans
};

}  // namespace tnm
