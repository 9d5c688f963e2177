#include "construct/river_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <unordered_map>

#include <fmt/format.h>

#include "model/point_store.hpp"

namespace tnm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Pool-adjacent-violators: replaces h by its least-squares non-increasing fit.
void isotonic_nonincreasing(std::span<double> h) {
  std::vector<double> sum;
  std::vector<std::size_t> cnt;
  for (const double x : h) {
    sum.push_back(x);
    cnt.push_back(1);
    while (sum.size() >= 2) {
      const std::size_t b = sum.size() - 1;
      // Merge while the earlier block's mean is below the later one's (an uphill step).
      if (!(sum[b - 1] * static_cast<double>(cnt[b]) < sum[b] * static_cast<double>(cnt[b - 1]))) break;
      sum[b - 1] += sum[b];
      cnt[b - 1] += cnt[b];
      sum.pop_back();
      cnt.pop_back();
    }
  }
  std::size_t k = 0;
  for (std::size_t b = 0; b < sum.size(); ++b) {
    const double mean = sum[b] / static_cast<double>(cnt[b]);
    for (std::size_t i = 0; i < cnt[b]; ++i) h[k++] = mean;
  }
}

}  // namespace

void fix_river_profiles(const Topology& topo, const NetworkParts& net, const CdtResult& cdt,
                        const RulesSection& rules, WorkPoints& points, ConstructionReport* report) {
  if (rules.rivers_monotone == MonotoneRule::off) return;
  std::vector<VertexId> bridge_vertices;
  for (const Bridge& b : topo.bridges) bridge_vertices.push_back(b.vertex);
  std::sort(bridge_vertices.begin(), bridge_vertices.end());
  const std::uint8_t kPinned = points.caller_fixed ? kPointLake | kFixedPointFlags : kPointLake;
  auto pinned = [&](std::uint32_t v) {
    return (points.flags[v] & kPinned) != 0 || std::binary_search(bridge_vertices.begin(), bridge_vertices.end(), v);
  };
  const auto& z = points.xyz;

  // Each river link in flow order.
  std::vector<RiverSequence> links;
  for (std::uint32_t n = 0; n < topo.networks.size(); ++n) {
    if (topo.networks[n].cls != NetworkClass::river) continue;
    for (LinkId l = 0; l < topo.networks[n].links.size(); ++l) {
      const std::uint32_t c = topo.link_part[n][l];
      const auto& ch = cdt.chains[c];
      const bool reverse = rules.rivers_flow == FlowDirection::auto_detect && !net.parts[c].closed &&
                           z[ch.front().vertex].z < z[ch.back().vertex].z;
      const auto chain = topo.chains[n].chain(l);
      RiverSequence rs{{chain.begin(), chain.end()},
                       fmt::format("river {} feature {}", topo.networks[n].name, topo.networks[n].links[l].feature)};
      if (reverse) std::reverse(rs.seq.begin(), rs.seq.end());
      links.push_back(std::move(rs));
    }
  }
  fix_river_sequences(links, points.xyz, pinned, rules.rivers_monotone, report);
}

void fix_river_sequences(const std::vector<RiverSequence>& input, std::vector<Vec3>& z,
                         const std::function<bool(std::uint32_t)>& pinned, MonotoneRule rule,
                         ConstructionReport* report) {
  if (rule == MonotoneRule::off) return;
  struct RiverLink {
    const std::vector<std::uint32_t>& seq;
    const std::string& label;
    std::uint64_t uphill = 0;
  };
  std::vector<RiverLink> links;
  links.reserve(input.size());
  for (const RiverSequence& rs : input) {
    RiverLink rl{rs.seq, rs.label, 0};
    for (std::size_t i = 0; i + 1 < rl.seq.size(); ++i)
      if (z[rl.seq[i + 1]].z > z[rl.seq[i]].z) ++rl.uphill;
    report->river_violations += rl.uphill;
    links.push_back(rl);
  }
  auto label = [&](const RiverLink& rl) -> const std::string& { return rl.label; };
  if (rule == MonotoneRule::report) {
    for (const RiverLink& rl : links)
      if (rl.uphill) report->warnings.push_back(fmt::format("{}: {} uphill steps (not fixed)", label(rl), rl.uphill));
    return;
  }

  std::unordered_map<VertexId, double> original, fitted;
  // Vertices of spans between pins that rise (no profile is monotone there), with the
  // height they are held at: the upstream pin's, so the river rises once, at the pin.
  std::vector<std::pair<VertexId, double>> frozen;
  std::vector<double> h;
  for (const RiverLink& rl : links) {
    const std::size_t m = rl.seq.size();
    h.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      h[i] = z[rl.seq[i]].z;
      original.emplace(rl.seq[i], h[i]);
    }
    if (rl.uphill) {
      // Spans between pins: [lo, hi) free vertices bounded above by the pin before
      // (or +inf) and below by the pin after (or -inf).
      std::size_t i = 0;
      while (i < m) {
        if (pinned(rl.seq[i])) { ++i; continue; }
        std::size_t j = i;
        while (j < m && !pinned(rl.seq[j])) ++j;
        const double upper = i > 0 ? h[i - 1] : kInf;
        const double lower = j < m ? h[j] : -kInf;
        if (upper < lower) {
          report->warnings.push_back(
              fmt::format("{}: rises from {:.3f} to {:.3f} m between fixed heights "
                          "(lake or bridge): held at {:.3f} m up to the higher one",
                          label(rl), upper, lower, upper));
          for (std::size_t k = i; k < j; ++k) {
            h[k] = upper;
            frozen.push_back({rl.seq[k], upper});
          }
        } else {
          isotonic_nonincreasing(std::span<double>(h.data() + i, j - i));
          for (std::size_t k = i; k < j; ++k) h[k] = std::clamp(h[k], lower, upper);
        }
        i = j;
      }
      for (std::size_t k = 0; k + 1 < m; ++k)
        if (pinned(rl.seq[k]) && pinned(rl.seq[k + 1]) && h[k] < h[k + 1])
          report->warnings.push_back(fmt::format("{}: rises from {:.3f} to {:.3f} m between fixed heights "
                                                 "(lake or bridge), left as is", label(rl), h[k], h[k + 1]));
    }
    for (std::size_t k = 0; k < m; ++k) {
      auto [it, fresh] = fitted.emplace(rl.seq[k], h[k]);
      if (!fresh) it->second = std::min(it->second, h[k]);
    }
  }
  std::sort(frozen.begin(), frozen.end());
  const auto reported = [&](VertexId v) {  // in a span reported above
    const auto it = std::lower_bound(frozen.begin(), frozen.end(), std::pair{v, -kInf});
    return it != frozen.end() && it->first == v;
  };

  // Bounds over the whole river graph. A free vertex's floor is the highest pin it
  // reaches downstream through free vertices, its ceiling the lowest pin that reaches it
  // from upstream through free vertices. Between the two every profile step can be
  // downhill; a fit below its floor (a tributary's low free source pulling a confluence
  // under a lake downstream) would force a rise into that pin, so the fit is clamped up
  // to it. Where floor > ceiling no profile is monotone: the vertex is held at its
  // ceiling and the river rises once, into the higher pin. Running minima downstream
  // keep both bounds (a free vertex's floor is at most its upstream neighbour's).
  std::vector<VertexId> verts;
  verts.reserve(original.size());
  for (const auto& [v, z0] : original) verts.push_back(v);
  std::sort(verts.begin(), verts.end());  // unordered_map order must not leak into results
  const auto local = [&](VertexId v) {
    return static_cast<std::uint32_t>(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin());
  };
  const std::size_t n = verts.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;  // upstream -> downstream
  for (const RiverLink& rl : links)
    for (std::size_t i = 0; i + 1 < rl.seq.size(); ++i)
      edges.push_back({local(rl.seq[i]), local(rl.seq[i + 1])});
  // Compressed adjacency: neighbours of u are adj[off[u] .. off[u + 1]).
  const auto compress = [&](bool downstream, std::vector<std::uint32_t>& off,
                            std::vector<std::uint32_t>& adj) {
    off.assign(n + 1, 0);
    for (const auto& [a, b] : edges) ++off[(downstream ? a : b) + 1];
    for (std::size_t u = 0; u < n; ++u) off[u + 1] += off[u];
    adj.resize(edges.size());
    std::vector<std::uint32_t> at(off.begin(), off.end() - 1);
    for (const auto& [a, b] : edges) adj[at[downstream ? a : b]++] = downstream ? b : a;
  };
  std::vector<std::uint32_t> down_off, down, up_off, up;
  compress(true, down_off, down);
  compress(false, up_off, up);
  std::vector<std::uint32_t> pins;
  for (std::uint32_t u = 0; u < n; ++u)
    if (pinned(verts[u])) pins.push_back(u);
  // Each pin in turn, the deciding one first, marks the free vertices it reaches that
  // no earlier pin did: the first pin to reach a vertex is the extreme one.
  const auto bound_from_pins = [&](const std::vector<std::uint32_t>& off,
                                   const std::vector<std::uint32_t>& adj, std::vector<double>& bound,
                                   double unset) {
    bound.assign(n, unset);
    std::vector<std::uint32_t> stack;
    for (const std::uint32_t p : pins) {
      stack.assign(1, p);
      while (!stack.empty()) {
        const std::uint32_t u = stack.back();
        stack.pop_back();
        for (std::uint32_t k = off[u]; k < off[u + 1]; ++k) {
          const std::uint32_t w = adj[k];
          if (bound[w] != unset || pinned(verts[w])) continue;
          bound[w] = z[verts[p]].z;
          stack.push_back(w);
        }
      }
    }
  };
  std::vector<double> floor, ceiling;
  const auto by_height = [&](std::uint32_t a, std::uint32_t b) {
    const double za = z[verts[a]].z, zb = z[verts[b]].z;
    return za != zb ? za < zb : a < b;
  };
  std::sort(pins.begin(), pins.end(), by_height);  // lowest first: ceilings downstream
  bound_from_pins(down_off, down, ceiling, kInf);
  std::reverse(pins.begin(), pins.end());  // highest first: floors upstream
  bound_from_pins(up_off, up, floor, -kInf);

  std::vector<char> held(n, 0);
  for (std::uint32_t u = 0; u < n; ++u) {
    const VertexId v = verts[u];
    if (pinned(v)) continue;
    if (floor[u] > ceiling[u]) {
      held[u] = 1;
      z[v].z = ceiling[u];
    } else {
      z[v].z = std::clamp(fitted.at(v), floor[u], ceiling[u]);
    }
  }

  // Shared vertices may now step up into another link: running minima downstream.
  for (bool changed = true; changed;) {
    changed = false;
    for (const RiverLink& rl : links)
      for (std::size_t i = 1; i < rl.seq.size(); ++i) {
        const VertexId v = rl.seq[i];
        if (z[v].z > z[rl.seq[i - 1]].z && !pinned(v) && !held[local(v)]) {
          z[v].z = z[rl.seq[i - 1]].z;
          changed = true;
        }
      }
  }

  // A rise left into a pinned vertex from a free one: the free vertex is held below by
  // a lower pin upstream, through another link (a confluence between a low bridge
  // upstream and a higher one downstream). No profile avoids it; say so.
  for (const RiverLink& rl : links)
    for (std::size_t i = 1; i < rl.seq.size(); ++i) {
      const VertexId a = rl.seq[i - 1], v = rl.seq[i];
      if (z[v].z > z[a].z && pinned(v) && !pinned(a) && !reported(a))
        report->warnings.push_back(
            fmt::format("{}: rises from {:.3f} to {:.3f} m into a fixed height (lake or bridge): a "
                        "lower one upstream holds the river below it, left as is",
                        label(rl), z[a].z, z[v].z));
    }

  for (const VertexId v : verts) {
    const double d = std::abs(z[v].z - original.at(v));
    if (d > 0) {
      ++report->river_fixed;
      report->river_max_change = std::max(report->river_max_change, d);
    }
  }
  for (const RiverLink& rl : links) {
    if (!rl.uphill) continue;
    double worst = 0;
    for (const VertexId v : rl.seq) worst = std::max(worst, std::abs(z[v].z - original.at(v)));
    report->warnings.push_back(fmt::format("{}: {} uphill steps, max change {:.3f} m", label(rl), rl.uphill, worst));
  }
}

}  // namespace tnm
