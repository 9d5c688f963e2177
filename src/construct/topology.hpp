#pragma once
// Nodes, links and heights of the networks in the triangulation (DESIGN.md section 3):
// where constraints meet, nodes in every network involved (crossings, bridges per
// rules.bridges, junctions), links between them, and one z per vertex.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "config/job_config.hpp"
#include "construct/cdt_build.hpp"
#include "construct/network_parts.hpp"
#include "construct/work_points.hpp"
#include "model/level.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct Topology {
  std::vector<CurveNetwork> networks;                 // node vertices are pre ids
  std::vector<LinkChains> chains;                     // per network; pre ids
  std::vector<std::vector<std::uint32_t>> link_part;  // per network, per link: its NetworkParts part
  std::vector<Bridge> bridges;                        // vertex is a pre id
  std::uint64_t crossings = 0;  // crossing and bridge nodes, over all networks
  std::uint64_t junctions = 0;  // junction nodes
};

// Every vertex on a constraint gets one z: each part through it proposes its own input
// z, or for a vertex it only passes through (an intersection, or another feature's
// vertex) the linear interpolation between its neighbouring input vertices by length
// along the part. Within a network the input z wins; between networks the class
// priority lake > river > coast > rail > road > other decides, except that at a bridge
// the lower network's z is the vertex z and the upper network's node keeps its own z
// (a deck of a network with z: sample is at least the water's z: see topology.cpp).
// A vertex is a node if it ends an open part or appears twice or more on the parts
// (of any network). Node kind per network: part end not shared -> end (border where
// clipped, or on a caller-fixed border/corner point); shared only within the network -> junction; shared with
// another network
// -> crossing, or bridge when (this class, other class) or the reverse is in
// rules.bridges (same class both ways: the earlier network is the upper one). Chains
// are split at nodes into links; a ring without a node is one closed link with an end
// node at its first vertex. Node and link ids follow (network, fid, part, position).
// points: z and flags (kPointNetwork, kPointNode, kPointLake) of chain vertices set;
// caller-fixed points (work_points.hpp) keep their z, so a tile border stays
// watertight even where only one tile's network touches it.
// The network that gives a vertex its z where several networks meet (build_topology's
// rule): `classes` are the classes of the networks there, in network order; a network is
// a deck where rules.bridges makes it the upper network over another one there (same
// pairing as build_topology); of the others the best class by the priority above wins,
// the earlier one on a tie; when every one is a deck, the best of all. Returns an index
// into classes (0 for a single network). The tiled job resolves its border points by it,
// so that a border point where a road crosses a river lying along the border takes the
// river's height, as the tile's own vertex would.
std::size_t height_network(std::span<const NetworkClass> classes, const RulesSection& rules);

Topology build_topology(const NetworkParts& net, const CdtResult& cdt, const std::vector<NetworkData>& networks,
                        const RulesSection& rules, WorkPoints& points);

}  // namespace tnm
