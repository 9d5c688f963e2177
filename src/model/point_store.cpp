#include "model/point_store.hpp"

namespace tnm {

void PointStore::permute(std::span<const VertexId> new_of_old) {
  std::vector<Vec3> xyz(xyz_.size());
  std::vector<std::uint8_t> flags(flags_.size());
  for (std::size_t i = 0; i < xyz_.size(); ++i) {
    xyz[new_of_old[i]] = xyz_[i];
    flags[new_of_old[i]] = flags_[i];
  }
  xyz_ = std::move(xyz);
  flags_ = std::move(flags);
}

Box2 PointStore::bounds() const {
  Box2 b;
  for (const auto& p : xyz_) b.expand(p.x, p.y);
  return b;
}

}  // namespace tnm
