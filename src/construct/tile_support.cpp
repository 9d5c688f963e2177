// Network heights on whole features and lake levels for tiled jobs (TILING.md pass 2).
// The same steps as build_finest_level's step 1 and 6 (network_heights.cpp,
// river_profile.cpp), run once over whole features so that every tile sees the final
// heights and a crossing's z is the same on both sides of a border. Junctions are
// found by exact coordinates, as the triangulation would merge them.
#include "construct/tile_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include <fmt/format.h>

#include "construct/lake_index.hpp"
#include "construct/lakes.hpp"
#include "construct/network_heights.hpp"
#include "construct/network_parts.hpp"
#include "construct/river_profile.hpp"
#include "core/error.hpp"

namespace tnm {
namespace {

// The river fix of build_finest_level on whole features. Vertices at exactly the same
// coordinates are one vertex (group); a group with a lake vertex has the lake's level
// and is pinned, as the lake wins a shared vertex in the triangulation. Links are the
// river parts split at nodes: groups that appear twice or more over all networks' parts
// (a ring's closing repeat excluded) and open part ends.
void fix_rivers_on_features(NetworkParts& net, const std::vector<NetworkData>& networks, const RulesSection& rules,
                            ConstructionReport* report) {
  if (rules.rivers_monotone == MonotoneRule::off) return;
  bool any_river = false;
  for (const NetworkPart& part : net.parts) any_river |= part.cls == NetworkClass::river && part.end > part.begin;
  if (!any_river) return;

  const auto V = static_cast<std::uint32_t>(net.size());
  std::vector<std::uint8_t> counted(V, 1);  // 0 = a ring's closing repeat
  std::vector<NetworkClass> cls(V);
  for (const NetworkPart& part : net.parts) {
    for (std::uint32_t v = part.begin; v < part.end; ++v) cls[v] = part.cls;
    if (part.closed && part.end - part.begin > 1 && net.xyz[part.end - 1].xy() == net.xyz[part.begin].xy())
      counted[part.end - 1] = 0;
  }
  std::vector<std::uint32_t> order(V);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return std::tie(net.xyz[a].x, net.xyz[a].y, a) < std::tie(net.xyz[b].x, net.xyz[b].y, b);
  });
  // rep[v]: the vertex standing for v's group (its first lake vertex, else its first
  // river vertex, else the first), appearances per representative.
  std::vector<std::uint32_t> rep(V), appearances(V, 0);
  std::vector<std::uint8_t> pin(V, 0);
  for (std::size_t i = 0; i < V;) {
    std::size_t j = i;
    while (j < V && net.xyz[order[j]].xy() == net.xyz[order[i]].xy()) ++j;
    std::uint32_t r = order[i], lake = kNone, river = kNone, count = 0;
    for (std::size_t k = i; k < j; ++k) {
      const std::uint32_t v = order[k];
      count += counted[v];
      if (cls[v] == NetworkClass::lake && lake == kNone) lake = v;
      if (cls[v] == NetworkClass::river && river == kNone) river = v;
    }
    if (lake != kNone) r = lake;
    else if (river != kNone) r = river;
    for (std::size_t k = i; k < j; ++k) rep[order[k]] = r;
    appearances[r] = count;
    pin[r] = lake != kNone || net.lake[r];
    i = j;
  }

  std::vector<RiverSequence> links;
  std::vector<std::uint32_t> pos;  // distinct consecutive groups of one part
  for (const NetworkPart& part : net.parts) {
    if (part.cls != NetworkClass::river || part.end == part.begin) continue;
    pos.clear();
    for (std::uint32_t v = part.begin; v < part.end; ++v)
      if (counted[v] && (pos.empty() || rep[pos.back()] != rep[v])) pos.push_back(v);
    if (part.closed && pos.size() > 1 && rep[pos.back()] == rep[pos.front()]) pos.pop_back();
    if (pos.size() < 2) continue;
    const std::size_t m = pos.size();
    auto is_node = [&](std::size_t k) {
      return appearances[rep[pos[k]]] >= 2 || (!part.closed && (k == 0 || k + 1 == m));
    };
    const std::string label = fmt::format("river {} feature {}", networks[part.network].input.name, part.fid);
    const bool reverse = rules.rivers_flow == FlowDirection::auto_detect && !part.closed &&
                         net.xyz[rep[pos.front()]].z < net.xyz[rep[pos.back()]].z;
    std::size_t start = 0;
    if (part.closed) {
      start = m;
      for (std::size_t k = 0; k < m; ++k)
        if (is_node(k)) { start = k; break; }
      if (start == m) start = 0;
    }
    const std::size_t steps = part.closed ? m : m - 1;
    std::vector<std::uint32_t> run{rep[pos[start]]};
    auto emit = [&] {
      RiverSequence rs{run, label};
      if (reverse) std::reverse(rs.seq.begin(), rs.seq.end());
      links.push_back(std::move(rs));
    };
    for (std::size_t s = 1; s <= steps; ++s) {
      const std::size_t k = (start + s) % m;
      run.push_back(rep[pos[k]]);
      if (is_node(k) || s == steps) {
        emit();
        run.assign(1, rep[pos[k]]);
      }
    }
  }
  // Lake groups take the lake level before the fix, as in the triangulation.
  for (std::uint32_t v = 0; v < V; ++v)
    if (pin[rep[v]] && cls[v] == NetworkClass::river) net.xyz[v].z = net.xyz[rep[v]].z;
  fix_river_sequences(links, net.xyz, [&](std::uint32_t v) { return pin[v] != 0; }, rules.rivers_monotone, report);
  for (std::uint32_t v = 0; v < V; ++v)
    if (cls[v] == NetworkClass::river) net.xyz[v].z = net.xyz[rep[v]].z;
}

}  // namespace

void prepare_network_heights(std::vector<NetworkData>& networks, const HeightSampler& sampler,
                             const RulesSection& rules, ConstructionReport* report) {
  ConstructionReport local;
  if (!report) report = &local;
  NetworkParts net = gather_network_parts(networks, nullptr, /*keep_every_point=*/true);
  const std::vector<Lake> lakes = resolve_network_heights(net, networks, sampler, &report->warnings);
  const LakeIndex lake_index(lake_rings(net, lakes));
  flatten_vertices_in_lakes(net, lake_index, lakes);
  fix_rivers_on_features(net, networks, rules, report);
  for (const NetworkPart& part : net.parts) {
    FeaturePart& fp = networks[part.network].layer.features[part.feature].parts[part.part];
    for (std::uint32_t v = part.begin; v < part.end; ++v) {
      if (!std::isfinite(net.xyz[v].z))
        throw RuntimeError(fmt::format("network {} feature {} part {}: no height at ({}, {}) after sampling",
                                       networks[part.network].input.name, part.fid, part.part, net.xyz[v].x,
                                       net.xyz[v].y));
      fp.points[v - part.begin].z = net.xyz[v].z;
    }
  }
}

struct LakeLevels::Impl {
  std::vector<double> level;
  LakeIndex index;
  Impl(std::vector<double> l, const std::vector<LakeRing>& rings) : level(std::move(l)), index(rings) {}
};

LakeLevels::LakeLevels(const std::vector<NetworkData>& networks) {
  std::vector<double> level;
  std::vector<LakeRing> rings;
  for (const NetworkData& nd : networks) {
    if (nd.input.cls != NetworkClass::lake) continue;
    for (const Feature& f : nd.layer.features) {
      double lo = std::numeric_limits<double>::infinity();
      for (const FeaturePart& p : f.parts)
        for (const Vec3& q : p.points)
          if (std::isfinite(q.z)) lo = std::min(lo, q.z);
      if (!std::isfinite(lo)) continue;  // not prepared: no level to give
      const auto id = static_cast<std::uint32_t>(level.size());
      level.push_back(lo);
      for (const FeaturePart& p : f.parts) {
        if (!p.closed) continue;
        LakeRing r;
        r.lake = id;
        for (const Vec3& q : p.points)
          if (r.points.empty() || r.points.back() != q.xy()) r.points.push_back(q.xy());
        if (r.points.size() > 1 && r.points.back() == r.points.front()) r.points.pop_back();
        if (r.points.size() >= 3) rings.push_back(std::move(r));
      }
    }
  }
  impl_ = std::make_unique<Impl>(std::move(level), rings);
}

LakeLevels::~LakeLevels() = default;
LakeLevels::LakeLevels(LakeLevels&&) noexcept = default;

std::optional<double> LakeLevels::level_at(Vec2 p) const {
  const std::uint32_t l = impl_->index.lake_at(p);
  if (l == kNone) return std::nullopt;
  return impl_->level[l];
}

}  // namespace tnm
