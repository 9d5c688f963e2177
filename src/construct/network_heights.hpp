#pragma once
// z resolution for the networks (DESIGN.md section 3, step 1): sampled z from the
// terrain, one level per lake, network vertices inside lakes at the lake level.
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "construct/lake_index.hpp"
#include "construct/lakes.hpp"
#include "construct/network_parts.hpp"

namespace tnm {

// NaN z of non-lake networks is sampled from the terrain (sample_heights). Each lake
// feature gets one level, written to all its vertices: the minimum of its z values
// (a warning if they differ or some are missing), or, when it has none, the lowest
// terrain height sampled at its shore vertices. Returns the lakes in part order.
std::vector<Lake> resolve_network_heights(NetworkParts& net, const std::vector<NetworkData>& networks,
                                          std::span<const Vec3> terrain, std::vector<std::string>* warnings);

// The same with the terrain heights from `sampler` (called once, with every query in
// part order; not called when there is nothing to sample).
using NetworkHeightSampler = std::function<std::vector<double>(std::span<const Vec2>)>;
std::vector<Lake> resolve_network_heights(NetworkParts& net, const std::vector<NetworkData>& networks,
                                          const NetworkHeightSampler& sampler, std::vector<std::string>* warnings);

// Non-lake vertices strictly inside a lake take its level: river vertices always (the
// water runs through the lake flat), others only where their z was sampled (a road or
// rail with its own z over a lake is a bridge or causeway and keeps it).
void flatten_vertices_in_lakes(NetworkParts& net, const LakeIndex& index, const std::vector<Lake>& lakes);

}  // namespace tnm
