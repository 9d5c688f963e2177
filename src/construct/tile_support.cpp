// Network heights on whole features and lake levels for tiled jobs (TILING.md pass 2).
// The same steps as build_finest_level's step 1 and 6 (network_heights.cpp,
// river_profile.cpp), run once over whole features so that every tile sees the final
// heights and a crossing's z is the same on both sides of a border. Junctions are
// found by exact coordinates, as the triangulation would merge them.
#include "construct/tile_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "construct/lake_index.hpp"
#include "construct/lakes.hpp"
#include "construct/network_heights.hpp"
#include "construct/network_parts.hpp"
#include "construct/river_profile.hpp"
#include "core/error.hpp"
#include "model/predicates.hpp"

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

// ---- river junctions between vertices ----
//
// Where two river parts cross, or one's vertex lies on the other's segment, the
// triangulation of a tile makes a junction: a vertex of both, which the river fix
// shares between them. The features carry no vertex there, so the fix on whole
// features below would not see the junction, and a tile would pin a border crossing
// next to it at a height the junction then contradicts (a tributary joining a lower
// river just before a border ran 246 m uphill into the border). Such points are
// inserted into the features as vertices of every river part through them; their z is
// what the triangulation gives a vertex a part only passes through (set_junction_heights).

struct RiverSegment {
  std::uint32_t network, feature, part, index;  // points[index] -> points[index + 1]
  Vec2 a, b;
};

// Points to insert per part: (network, feature, part) -> (segment index, point).
using Insertions = std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>,
                            std::vector<std::pair<std::uint32_t, Vec2>>>;

// Whether p lies strictly inside segment a-b (exactly on its line, between its ends).
bool strictly_on(Vec2 a, Vec2 b, Vec2 p) {
  if (orient2d(a, b, p) != 0 || p == a || p == b) return false;
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

void find_junctions(const RiverSegment& s, const RiverSegment& t, Insertions& out) {
  if (s.network == t.network && s.feature == t.feature && s.part == t.part) return;  // not between parts
  const int o1 = orient2d(s.a, s.b, t.a), o2 = orient2d(s.a, s.b, t.b);
  const int o3 = orient2d(t.a, t.b, s.a), o4 = orient2d(t.a, t.b, s.b);
  auto add = [&](const RiverSegment& g, Vec2 p) {
    out[{g.network, g.feature, g.part}].push_back({g.index, p});
  };
  if (o1 * o2 < 0 && o3 * o4 < 0) {  // a proper crossing: one rounded point for both
    // On a vertical or horizontal segment (a river along a tile border line) the point
    // keeps that segment's x or y exactly, so the river stays on the line.
    const auto along = [](const RiverSegment& g, double x) {  // g's y at x
      return g.a.y + (x - g.a.x) * (g.b.y - g.a.y) / (g.b.x - g.a.x);
    };
    const auto across = [](const RiverSegment& g, double y) {  // g's x at y
      return g.a.x + (y - g.a.y) * (g.b.x - g.a.x) / (g.b.y - g.a.y);
    };
    Vec2 p;
    if (s.a.x == s.b.x && t.a.y == t.b.y) {
      p = {s.a.x, t.a.y};
    } else if (t.a.x == t.b.x && s.a.y == s.b.y) {
      p = {t.a.x, s.a.y};
    } else if (s.a.x == s.b.x) {
      p = {s.a.x, along(t, s.a.x)};
    } else if (t.a.x == t.b.x) {
      p = {t.a.x, along(s, t.a.x)};
    } else if (s.a.y == s.b.y) {
      p = {across(t, s.a.y), s.a.y};
    } else if (t.a.y == t.b.y) {
      p = {across(s, t.a.y), t.a.y};
    } else {
      const double dx = s.b.x - s.a.x, dy = s.b.y - s.a.y, ex = t.b.x - t.a.x, ey = t.b.y - t.a.y;
      const double u = ((t.a.x - s.a.x) * ey - (t.a.y - s.a.y) * ex) / (dx * ey - dy * ex);
      p = {s.a.x + u * dx, s.a.y + u * dy};
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    if (!(p == s.a || p == s.b)) add(s, p);
    if (!(p == t.a || p == t.b)) add(t, p);
    return;
  }
  // A vertex of one on the other's segment (a tributary ending on a river).
  for (const Vec2 p : {t.a, t.b})
    if (strictly_on(s.a, s.b, p)) add(s, p);
  for (const Vec2 p : {s.a, s.b})
    if (strictly_on(t.a, t.b, p)) add(t, p);
}

// Where several rivers cross at one place, each pair's rounded crossing may differ in
// the last bits: points within eps of each other become one, a vertex of a segment
// involved if one is that close (no point is inserted beside it), else the first in
// (x, y) order with the x of a vertical and the y of a horizontal segment involved.
void unify_junctions(Insertions& ins, const std::vector<NetworkData>& networks, double eps) {
  struct Candidate {
    Vec2 p;
    const std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>* part;
    std::size_t at;  // in ins[*part]
  };
  std::vector<Candidate> all;
  for (auto& [key, pts] : ins)
    for (std::size_t i = 0; i < pts.size(); ++i) all.push_back({pts[i].second, &key, i});
  std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.p.x, a.p.y) < std::tie(b.p.x, b.p.y);
  });
  const auto points_of = [&](const auto& key) -> const std::vector<Vec3>& {
    const auto [n, f, k] = key;
    return networks[n].layer.features[f].parts[k].points;
  };
  constexpr Vec2 kDrop{std::numeric_limits<double>::infinity(), 0};
  std::vector<std::uint8_t> done(all.size(), 0);
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (done[i]) continue;
    std::vector<std::size_t> cluster{i};
    for (std::size_t j = i + 1; j < all.size() && all[j].p.x - all[i].p.x <= eps; ++j)
      if (!done[j] && std::abs(all[j].p.y - all[i].p.y) <= eps) cluster.push_back(j);
    // A vertical or horizontal segment involved keeps its x or y exactly.
    Vec2 rep = all[i].p;
    bool fixed_x = false, fixed_y = false;
    for (const std::size_t c : cluster) {
      const auto& pts = points_of(*all[c].part);
      const std::uint32_t seg = ins[*all[c].part][all[c].at].first;
      if (!fixed_x && pts[seg].x == pts[seg + 1].x) {
        rep.x = pts[seg].x;
        fixed_x = true;
      }
      if (!fixed_y && pts[seg].y == pts[seg + 1].y) {
        rep.y = pts[seg].y;
        fixed_y = true;
      }
    }
    for (const std::size_t c : cluster) {
      const auto& pts = points_of(*all[c].part);
      const std::uint32_t seg = ins[*all[c].part][all[c].at].first;
      for (const std::uint32_t e : {seg, seg + 1})
        if (std::abs(pts[e].x - all[i].p.x) <= eps && std::abs(pts[e].y - all[i].p.y) <= eps)
          rep = pts[e].xy();
    }
    for (const std::size_t c : cluster) {
      done[c] = 1;
      auto& entry = ins[*all[c].part][all[c].at];
      const auto& pts = points_of(*all[c].part);
      const bool is_end = pts[entry.first].xy() == rep || pts[entry.first + 1].xy() == rep;
      entry.second = is_end ? kDrop : rep;
    }
  }
  for (auto& [key, pts] : ins) std::erase_if(pts, [&](const auto& e) { return std::isinf(e.second.x); });
}

// Inserts the junction points into the river features; marks (per part, per point) the
// points inserted.
std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, std::vector<std::uint8_t>>
insert_river_junctions(std::vector<NetworkData>& networks) {
  std::vector<RiverSegment> segs;
  Box2 box;
  for (std::uint32_t n = 0; n < networks.size(); ++n) {
    if (networks[n].input.cls != NetworkClass::river) continue;
    const auto& feats = networks[n].layer.features;
    for (std::uint32_t f = 0; f < feats.size(); ++f)
      for (std::uint32_t k = 0; k < feats[f].parts.size(); ++k) {
        const auto& pts = feats[f].parts[k].points;
        for (std::uint32_t i = 0; i + 1 < pts.size(); ++i) {
          if (pts[i].xy() == pts[i + 1].xy()) continue;
          segs.push_back({n, f, k, i, pts[i].xy(), pts[i + 1].xy()});
          box.expand(pts[i].x, pts[i].y);
          box.expand(pts[i + 1].x, pts[i + 1].y);
        }
      }
  }
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, std::vector<std::uint8_t>> inserted;
  if (segs.size() < 2) return inserted;
  // A uniform grid of about one segment per cell; a pair is tested in the first cell
  // (in scan order) both its boxes cover.
  const double area = std::max(box.width() * box.height(), 1e-300);
  const double cell = std::max(std::sqrt(area / static_cast<double>(segs.size())),
                               1e-9 * std::max(box.width(), box.height()));
  const auto cols = static_cast<std::int64_t>(std::min(4096.0, std::floor(box.width() / cell) + 1));
  const auto rows = static_cast<std::int64_t>(std::min(4096.0, std::floor(box.height() / cell) + 1));
  const double cw = std::max(box.width() / static_cast<double>(cols), 1e-300);
  const double ch = std::max(box.height() / static_cast<double>(rows), 1e-300);
  auto col = [&](double x) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((x - box.min_x) / cw), 0, cols - 1);
  };
  auto row = [&](double y) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((y - box.min_y) / ch), 0, rows - 1);
  };
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(cols * rows));
  struct Cells {
    std::int64_t c0, r0, c1, r1;
  };
  std::vector<Cells> span(segs.size());
  for (std::uint32_t i = 0; i < segs.size(); ++i) {
    const RiverSegment& g = segs[i];
    span[i] = {col(std::min(g.a.x, g.b.x)), row(std::min(g.a.y, g.b.y)), col(std::max(g.a.x, g.b.x)),
               row(std::max(g.a.y, g.b.y))};
    for (std::int64_t r = span[i].r0; r <= span[i].r1; ++r)
      for (std::int64_t c = span[i].c0; c <= span[i].c1; ++c)
        grid[static_cast<std::size_t>(r * cols + c)].push_back(i);
  }
  Insertions ins;
  for (std::int64_t r = 0; r < rows; ++r)
    for (std::int64_t c = 0; c < cols; ++c) {
      const auto& in_cell = grid[static_cast<std::size_t>(r * cols + c)];
      for (std::size_t x = 0; x < in_cell.size(); ++x)
        for (std::size_t y = x + 1; y < in_cell.size(); ++y) {
          const Cells &p = span[in_cell[x]], &q = span[in_cell[y]];
          if (std::max(p.c0, q.c0) != c || std::max(p.r0, q.r0) != r) continue;  // tested in an earlier cell
          find_junctions(segs[in_cell[x]], segs[in_cell[y]], ins);
        }
    }
  unify_junctions(ins, networks, 1e-9 * std::max(box.width(), box.height()));
  for (auto& [key, pts] : ins) {
    const auto [n, f, k] = key;
    std::vector<Vec3>& part = networks[n].layer.features[f].parts[k].points;
    // Along each segment by distance from its start; one point once.
    std::sort(pts.begin(), pts.end(), [&](const auto& u, const auto& v) {
      if (u.first != v.first) return u.first < v.first;
      const Vec2 a = part[u.first].xy();
      const double du = (u.second.x - a.x) * (u.second.x - a.x) + (u.second.y - a.y) * (u.second.y - a.y);
      const double dv = (v.second.x - a.x) * (v.second.x - a.x) + (v.second.y - a.y) * (v.second.y - a.y);
      return du != dv ? du < dv : std::tie(u.second.x, u.second.y) < std::tie(v.second.x, v.second.y);
    });
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    std::vector<Vec3> out;
    std::vector<std::uint8_t> mark;
    std::size_t next = 0;
    for (std::uint32_t i = 0; i < part.size(); ++i) {
      out.push_back(part[i]);
      mark.push_back(0);
      for (; next < pts.size() && pts[next].first == i; ++next) {
        out.push_back({pts[next].second.x, pts[next].second.y, std::numeric_limits<double>::quiet_NaN()});
        mark.push_back(1);
      }
    }
    part = std::move(out);
    inserted[key] = std::move(mark);
  }
  return inserted;
}

// The inserted junctions' z: at a point where some part has a vertex of its own, that
// vertex's z (the first such river part in network, fid, part order); else the first part's
// linear interpolation by length between its own vertices either side; every part
// through the point takes it.
void set_junction_heights(NetworkParts& net,
                          const std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>,
                                         std::vector<std::uint8_t>>& inserted) {
  if (inserted.empty()) return;
  std::vector<std::uint8_t> mark(net.size(), 0);
  for (const NetworkPart& part : net.parts)
    if (const auto it = inserted.find({part.network, part.feature, part.part}); it != inserted.end())
      for (std::uint32_t v = part.begin; v < part.end; ++v) mark[v] = it->second[v - part.begin];
  std::map<std::pair<double, double>, double> given, passing;
  for (const NetworkPart& part : net.parts)
    for (std::uint32_t v = part.begin; v < part.end; ++v) {
      const Vec3& p = net.xyz[v];
      if (!mark[v]) {
        if (part.cls == NetworkClass::river) given.emplace(std::pair{p.x, p.y}, p.z);
        continue;
      }
      std::uint32_t a = v, b = v;
      while (a > part.begin && mark[a]) --a;
      while (b + 1 < part.end && mark[b]) ++b;
      double before = 0, after = 0;
      for (std::uint32_t i = a; i < v; ++i)
        before += std::hypot(net.xyz[i + 1].x - net.xyz[i].x, net.xyz[i + 1].y - net.xyz[i].y);
      for (std::uint32_t i = v; i < b; ++i)
        after += std::hypot(net.xyz[i + 1].x - net.xyz[i].x, net.xyz[i + 1].y - net.xyz[i].y);
      const double za = net.xyz[a].z, zb = net.xyz[b].z;
      const double z = mark[a]              ? zb
                       : mark[b]            ? za
                       : before + after > 0 ? za + (zb - za) * before / (before + after)
                                            : za;
      passing.emplace(std::pair{p.x, p.y}, z);
    }
  for (std::uint32_t v = 0; v < net.size(); ++v) {
    if (!mark[v]) continue;
    const std::pair<double, double> at{net.xyz[v].x, net.xyz[v].y};
    const auto g = given.find(at);
    net.xyz[v].z = g != given.end() ? g->second : passing.at(at);
  }
}

}  // namespace

void prepare_network_heights(std::vector<NetworkData>& networks, const HeightSampler& sampler,
                             const RulesSection& rules, ConstructionReport* report) {
  ConstructionReport local;
  if (!report) report = &local;
  const auto junctions = insert_river_junctions(networks);
  NetworkParts net = gather_network_parts(networks, nullptr, /*keep_every_point=*/true);
  const std::vector<Lake> lakes = resolve_network_heights(net, networks, sampler, &report->warnings);
  set_junction_heights(net, junctions);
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
