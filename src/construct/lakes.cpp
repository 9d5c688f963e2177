#include "construct/lakes.hpp"

#include "model/point_store.hpp"

namespace tnm {

std::vector<LakeRing> lake_rings(const NetworkParts& net, const std::vector<Lake>& lakes) {
  std::vector<LakeRing> rings;
  for (std::uint32_t l = 0; l < lakes.size(); ++l)
    for (std::uint32_t p = lakes[l].first_part; p < lakes[l].end_part; ++p) {
      const NetworkPart& part = net.parts[p];
      if (!part.closed || part.end - part.begin < 3) continue;
      LakeRing r;
      r.lake = l;
      for (std::uint32_t v = part.begin; v < part.end; ++v) r.points.push_back(net.xyz[v].xy());
      rings.push_back(std::move(r));
    }
  return rings;
}

void apply_lakes_to_samples(WorkPoints& points, const LakeIndex& index, const std::vector<Lake>& lakes,
                            bool drop_interior, ConstructionReport* report) {
  if (index.empty()) return;
  const Box2& box = index.bounds();
  for (std::uint32_t i = 0; i < points.first_network; ++i) {
    if (points.flags[i] == 0) continue;
    const Vec3& p = points.xyz[i];
    if (!box.contains(p.x, p.y)) continue;
    const std::uint32_t lake = index.lake_at(p.xy());
    if (lake == kNone) continue;
    if (drop_interior && !(points.flags[i] & kFixedPointFlags)) {
      points.flags[i] = 0;
      ++report->samples_lake_dropped;
    } else {
      points.xyz[i].z = lakes[lake].level;
      points.flags[i] |= kPointLake;
      ++report->samples_lake_set;
    }
  }
}

}  // namespace tnm
