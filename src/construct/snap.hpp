#pragma once
// Snap (DESIGN.md section 3, step 3): network heights overrule terrain, so terrain
// samples closer than `snap` (2D) to a network vertex or segment are dropped.
#include <cstdint>

#include "construct/network_parts.hpp"
#include "construct/work_points.hpp"

namespace tnm {

// Drops (flags = 0) terrain samples, pre ids [0, first_network), whose distance to any
// network segment (ring closing edges included) is < snap, and, whatever snap is, those
// within 1e-9 of the samples' extent of a segment but not exactly on it; samples flagged
// kFixedPointFlags (border, corner, locked) are kept. Returns the number dropped. A bucket grid over the
// samples and a walk along each segment make this O(samples + network length / cell).
std::uint64_t snap_samples(WorkPoints& points, const NetworkParts& net, double snap);

}  // namespace tnm
