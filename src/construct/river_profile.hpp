#pragma once
// River profiles (DESIGN.md section 3, step 3): heights along every river link must be
// non-increasing downstream.
//
// Least-squares isotonic regression (pool-adjacent-violators, Ayer et al. 1955; Barlow
// et al. 1972) along each link in flow order, with lake and bridge vertices pinned:
// between two pins the fit is clamped to the pins' range, which is the exact
// constrained least-squares solution; a span whose pins themselves rise is reported,
// and its free vertices are held at the upstream pin's height, so the river rises once,
// into the higher pin (no profile avoids that rise; this one has no other). Vertices
// shared by several river links take the lowest of their fits. Over the whole river
// graph every free vertex then has a floor (the highest pin it reaches downstream through
// free vertices) and a ceiling (the lowest pin reaching it from upstream): its fit is
// clamped to them, or, where floor > ceiling (no monotone profile exists), held at the
// ceiling. Running minima are applied downstream until every link is non-increasing
// (values only go down, so this terminates; they keep the bounds). A low tributary thus
// never pulls a confluence under a lake downstream. Guarantee: with monotone: fix every river link is
// non-increasing downstream except across reported pinned spans and, reported too, at
// a rise into a pin from a vertex a lower pin upstream holds below it (through a
// confluence: no profile avoids that rise; `tnm qa` tells it by the same rule).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "construct/cdt_build.hpp"
#include "construct/network_parts.hpp"
#include "construct/topology.hpp"
#include "construct/work_points.hpp"
#include "model/tn_model.hpp"

namespace tnm {

// Flow: rules.rivers_flow digitized = part order; auto_detect = per part, downstream
// towards its lower end. Counts uphill steps into report->river_violations (unless
// monotone is off); with fix changes points z and fills river_fixed, river_max_change
// and one warning per link fixed.
// Pinned: lake vertices, bridge vertices and caller-fixed points (work_points.hpp: a
// tile's border heights are shared with its neighbour and never change).
void fix_river_profiles(const Topology& topo, const NetworkParts& net, const CdtResult& cdt,
                        const RulesSection& rules, WorkPoints& points, ConstructionReport* report);

// The algorithm itself, on river links given as vertex sequences in flow order over
// xyz (a vertex shared by several links is one index): counts, fixes per `rule` as
// above and reports under each link's label. Used by fix_river_profiles and by
// prepare_network_heights (tile_support.hpp) on whole features.
struct RiverSequence {
  std::vector<std::uint32_t> seq;
  std::string label;  // "river <network> feature <fid>"
};
void fix_river_sequences(const std::vector<RiverSequence>& links, std::vector<Vec3>& xyz,
                         const std::function<bool(std::uint32_t)>& pinned, MonotoneRule rule,
                         ConstructionReport* report);

}  // namespace tnm
