#pragma once
// Lakes (DESIGN.md section 3, step 3): one level per lake feature; terrain samples
// strictly inside a lake are set to that level or dropped (rules.lakes_drop_interior).
#include <cstdint>
#include <vector>

#include "construct/lake_index.hpp"
#include "construct/network_parts.hpp"
#include "construct/work_points.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct Lake {
  std::uint32_t network = 0, feature = 0;
  std::int64_t fid = -1;
  double level = 0;
  std::uint32_t first_part = 0, end_part = 0;  // its parts: NetworkParts::parts[first, end)
};

// The closed parts of every lake, as rings of the lake index.
std::vector<LakeRing> lake_rings(const NetworkParts& net, const std::vector<Lake>& lakes);

// Terrain samples (pre ids [0, first_network) with flags != 0) strictly inside a lake
// get its level and kPointLake, or are dropped (flags = 0) when drop_interior; fixed
// points (kFixedPointFlags) are never dropped, they take the level. Counts into report.samples_lake_set / _dropped.
void apply_lakes_to_samples(WorkPoints& points, const LakeIndex& index, const std::vector<Lake>& lakes,
                            bool drop_interior, ConstructionReport* report);

}  // namespace tnm
