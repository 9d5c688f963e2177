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
// (a ring's closing repeat excluded) and open part ends. Returns, for the steps after
// it, per part whether it flows against its point order and per vertex whether its
// height is pinned (empty without a fix).
struct RiverFlow {
  std::vector<std::uint8_t> reversed;  // per part of net
  std::vector<std::uint8_t> pinned;    // per vertex of net
};
RiverFlow fix_rivers_on_features(NetworkParts& net, const std::vector<NetworkData>& networks,
                                 const RulesSection& rules, ConstructionReport* report) {
  RiverFlow flow;
  if (rules.rivers_monotone == MonotoneRule::off) return flow;
  bool any_river = false;
  for (const NetworkPart& part : net.parts) any_river |= part.cls == NetworkClass::river && part.end > part.begin;
  if (!any_river) return flow;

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
  flow.reversed.assign(net.parts.size(), 0);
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
    flow.reversed[static_cast<std::size_t>(&part - net.parts.data())] = reverse;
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
  flow.pinned.resize(V);
  for (std::uint32_t v = 0; v < V; ++v) flow.pinned[v] = pin[rep[v]];
  return flow;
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

struct Segment {
  std::uint32_t network, feature, part, index;  // points[index] -> points[index + 1] (or [0])
  Vec2 a, b;
  bool lake = false;
  double level = std::numeric_limits<double>::quiet_NaN();  // a lake's level
};

// A point to insert after points[index] of a part, with its z (NaN: set later).
struct Insertion {
  std::uint32_t index;
  Vec2 p;
  double z;
  bool operator==(const Insertion&) const = default;
};
using PartKey = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>;  // network, feature, part
using Insertions = std::map<PartKey, std::vector<Insertion>>;
using InsertedMarks = std::map<PartKey, std::vector<std::uint8_t>>;  // 1 = an inserted point

// Whether p lies strictly inside segment a-b (exactly on its line, between its ends).
bool strictly_on(Vec2 a, Vec2 b, Vec2 p) {
  if (orient2d(a, b, p) != 0 || p == a || p == b) return false;
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

// The points where segments s and t of two parts meet, for both parts: a proper
// crossing, or a vertex of one strictly inside the other. Their z is the level of the
// lake involved (the lake wins a shared vertex), else NaN.
void find_junctions(const Segment& s, const Segment& t, Insertions& out) {
  if (s.network == t.network && s.feature == t.feature && s.part == t.part) return;  // not between parts
  const int o1 = orient2d(s.a, s.b, t.a), o2 = orient2d(s.a, s.b, t.b);
  const int o3 = orient2d(t.a, t.b, s.a), o4 = orient2d(t.a, t.b, s.b);
  const double z = s.lake ? s.level : t.level;
  auto add = [&](const Segment& g, Vec2 p) {
    out[{g.network, g.feature, g.part}].push_back({g.index, p, z});
  };
  if (o1 * o2 < 0 && o3 * o4 < 0) {  // a proper crossing: one rounded point for both
    // On a vertical or horizontal segment (a river along a tile border line) the point
    // keeps that segment's x or y exactly, so the river stays on the line.
    const auto along = [](const Segment& g, double x) {  // g's y at x
      return g.a.y + (x - g.a.x) * (g.b.y - g.a.y) / (g.b.x - g.a.x);
    };
    const auto across = [](const Segment& g, double y) {  // g's x at y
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
    const PartKey* part;
    std::size_t at;  // in ins[*part]
  };
  std::vector<Candidate> all;
  for (auto& [key, pts] : ins)
    for (std::size_t i = 0; i < pts.size(); ++i) all.push_back({pts[i].p, &key, i});
  std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.p.x, a.p.y) < std::tie(b.p.x, b.p.y);
  });
  const auto points_of = [&](const PartKey& key) -> const std::vector<Vec3>& {
    const auto [n, f, k] = key;
    return networks[n].layer.features[f].parts[k].points;
  };
  // The end points of an insertion's segment (a ring's last segment closes it).
  const auto ends_of = [&](const Candidate& c) {
    const auto& pts = points_of(*c.part);
    const std::uint32_t seg = ins[*c.part][c.at].index;
    return std::pair{pts[seg].xy(), pts[seg + 1 < pts.size() ? seg + 1 : 0].xy()};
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
      const auto [a, b] = ends_of(all[c]);
      if (!fixed_x && a.x == b.x) {
        rep.x = a.x;
        fixed_x = true;
      }
      if (!fixed_y && a.y == b.y) {
        rep.y = a.y;
        fixed_y = true;
      }
    }
    for (const std::size_t c : cluster) {
      const auto [a, b] = ends_of(all[c]);
      for (const Vec2 e : {a, b})
        if (std::abs(e.x - all[i].p.x) <= eps && std::abs(e.y - all[i].p.y) <= eps) rep = e;
    }
    for (const std::size_t c : cluster) {
      done[c] = 1;
      const auto [a, b] = ends_of(all[c]);
      ins[*all[c].part][all[c].at].p = a == rep || b == rep ? kDrop : rep;
    }
  }
  for (auto& [key, pts] : ins) std::erase_if(pts, [&](const Insertion& e) { return std::isinf(e.p.x); });
}

// The segments of every part of the classes `wanted` accepts (a ring's closing one
// included). A lake's segments carry its level (its points' z, resolved); those of a
// lake without one are left out.
template <class Wanted>
std::vector<Segment> part_segments(const std::vector<NetworkData>& networks, Wanted&& wanted) {
  std::vector<Segment> segs;
  for (std::uint32_t n = 0; n < networks.size(); ++n) {
    const NetworkClass cls = networks[n].input.cls;
    const bool lake = cls == NetworkClass::lake;
    if (!wanted(cls)) continue;
    const auto& feats = networks[n].layer.features;
    for (std::uint32_t f = 0; f < feats.size(); ++f)
      for (std::uint32_t k = 0; k < feats[f].parts.size(); ++k) {
        const FeaturePart& part = feats[f].parts[k];
        const auto& pts = part.points;
        const auto m = static_cast<std::uint32_t>(pts.size());
        if (m < 2 || (lake && !std::isfinite(pts[0].z))) continue;
        const std::uint32_t last = part.closed && m > 2 && pts.back().xy() != pts.front().xy() ? m : m - 1;
        for (std::uint32_t i = 0; i < last; ++i) {
          const Vec2 a = pts[i].xy(), b = pts[(i + 1) % m].xy();
          if (a == b) continue;
          Segment s{n, f, k, i, a, b, lake};
          if (lake) s.level = pts[0].z;
          segs.push_back(s);
        }
      }
  }
  return segs;
}

// The junctions between the segments' parts (find_junctions) of the pairs `wanted`
// accepts, unified (unify_junctions).
Insertions junctions_between(const std::vector<Segment>& segs, const std::vector<NetworkData>& networks,
                             bool (*wanted)(const Segment&, const Segment&)) {
  Insertions ins;
  if (segs.size() < 2) return ins;
  Box2 box;
  for (const Segment& g : segs) {
    box.expand(g.a.x, g.a.y);
    box.expand(g.b.x, g.b.y);
  }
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
    const Segment& g = segs[i];
    span[i] = {col(std::min(g.a.x, g.b.x)), row(std::min(g.a.y, g.b.y)), col(std::max(g.a.x, g.b.x)),
               row(std::max(g.a.y, g.b.y))};
    for (std::int64_t r = span[i].r0; r <= span[i].r1; ++r)
      for (std::int64_t c = span[i].c0; c <= span[i].c1; ++c)
        grid[static_cast<std::size_t>(r * cols + c)].push_back(i);
  }
  for (std::int64_t r = 0; r < rows; ++r)
    for (std::int64_t c = 0; c < cols; ++c) {
      const auto& in_cell = grid[static_cast<std::size_t>(r * cols + c)];
      for (std::size_t x = 0; x < in_cell.size(); ++x)
        for (std::size_t y = x + 1; y < in_cell.size(); ++y) {
          const Cells &p = span[in_cell[x]], &q = span[in_cell[y]];
          if (std::max(p.c0, q.c0) != c || std::max(p.r0, q.r0) != r) continue;  // tested in an earlier cell
          if (wanted(segs[in_cell[x]], segs[in_cell[y]]))
            find_junctions(segs[in_cell[x]], segs[in_cell[y]], ins);
        }
    }
  unify_junctions(ins, networks, 1e-9 * std::max(box.width(), box.height()));
  return ins;
}

// Inserts the points into their parts (along each segment by distance from its start,
// one point once); marks, per part and point, the points inserted.
InsertedMarks insert_points(std::vector<NetworkData>& networks, Insertions& ins) {
  InsertedMarks inserted;
  for (auto& [key, pts] : ins) {
    const auto [n, f, k] = key;
    std::vector<Vec3>& part = networks[n].layer.features[f].parts[k].points;
    std::sort(pts.begin(), pts.end(), [&](const Insertion& u, const Insertion& v) {
      if (u.index != v.index) return u.index < v.index;
      const Vec2 a = part[u.index].xy();
      const double du = (u.p.x - a.x) * (u.p.x - a.x) + (u.p.y - a.y) * (u.p.y - a.y);
      const double dv = (v.p.x - a.x) * (v.p.x - a.x) + (v.p.y - a.y) * (v.p.y - a.y);
      return du != dv ? du < dv : std::tie(u.p.x, u.p.y) < std::tie(v.p.x, v.p.y);
    });
    pts.erase(
        std::unique(pts.begin(), pts.end(),
                    [](const Insertion& u, const Insertion& v) { return u.index == v.index && u.p == v.p; }),
        pts.end());
    std::vector<Vec3> out;
    std::vector<std::uint8_t> mark;
    std::size_t next = 0;
    for (std::uint32_t i = 0; i < part.size(); ++i) {
      out.push_back(part[i]);
      mark.push_back(0);
      for (; next < pts.size() && pts[next].index == i; ++next) {
        out.push_back({pts[next].p.x, pts[next].p.y, pts[next].z});
        mark.push_back(1);
      }
    }
    part = std::move(out);
    inserted[key] = std::move(mark);
  }
  return inserted;
}

// Junctions between river parts (their z set later, set_junction_heights).
InsertedMarks insert_river_junctions(std::vector<NetworkData>& networks) {
  Insertions ins =
      junctions_between(part_segments(networks, [](NetworkClass c) { return c == NetworkClass::river; }),
                        networks, [](const Segment&, const Segment&) { return true; });
  return insert_points(networks, ins);
}

// Where a network crosses a lake's shore between their vertices, a tile's triangulation
// makes a vertex of both at the lake's level (the lake wins a shared vertex; a river's
// is pinned and ends its links). The whole features must have it too:
// - the river fix: a border crossing upstream of the shore otherwise kept the river's
//   own interpolation, below the level, and the river rose from the border into the
//   lake (Jacksboro river 1003 in some tilings, +2.4 m);
// - the border points on a road lying along a tile border: they take the road's height
//   there, which was its interpolation between its vertices outside the lake, 36 m
//   above the level inside it, where the tile has the road at the level from shore to
//   shore.
// The point goes into both the network and the shore ring, at the lake's level (the
// levels are resolved by now, so the ring's new vertex never alters one). A class
// bridged over lakes (rules.bridges) keeps its own heights there. Returns whether any
// point was inserted.
bool insert_shore_crossings(std::vector<NetworkData>& networks, const RulesSection& rules) {
  const auto bridged = [&](NetworkClass c) {
    for (const auto& [upper, lower] : rules.bridges)
      if ((upper == c && lower == NetworkClass::lake) || (upper == NetworkClass::lake && lower == c))
        return true;
    return false;
  };
  Insertions ins =
      junctions_between(part_segments(networks, [&](NetworkClass c) { return !bridged(c); }), networks,
                        [](const Segment& s, const Segment& t) { return s.lake != t.lake; });
  return !insert_points(networks, ins).empty();
}

// The inserted junctions' z: at a point where some part has a vertex of its own, that
// vertex's z (the first such river part in network, fid, part order); else the first part's
// linear interpolation by length between its own vertices either side; every part
// through the point takes it.
void set_junction_heights(NetworkParts& net, const InsertedMarks& inserted) {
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

// A rise the fix leaves (into a pinned height above a pin upstream that holds the river
// below it) becomes a step at its pinned end: a vertex kStep before it on the segment,
// at the height before. The points the tiles interpolate on the segment (border
// crossings, bridges) then stay at the lower height; each took a share of the rise
// before, and was a rise of its own into a fixed height. A vertical or horizontal
// segment keeps its x or y.
void insert_river_steps(const NetworkParts& net, const RiverFlow& flow, std::vector<NetworkData>& networks) {
  constexpr double kStep = 0.01;  // m
  if (flow.pinned.empty()) return;
  Insertions ins;
  for (std::size_t p = 0; p < net.parts.size(); ++p) {
    const NetworkPart& part = net.parts[p];
    if (part.cls != NetworkClass::river || part.closed) continue;
    for (std::uint32_t i = part.begin; i + 1 < part.end; ++i) {
      const std::uint32_t a = flow.reversed[p] ? i + 1 : i, b = flow.reversed[p] ? i : i + 1;  // a -> b
      const Vec3 &pa = net.xyz[a], &pb = net.xyz[b];
      if (!(pb.z > pa.z) || !flow.pinned[b]) continue;
      const double t = std::min(0.5, kStep / std::hypot(pb.x - pa.x, pb.y - pa.y));
      const Vec2 w{pb.x + (pa.x - pb.x) * t, pb.y + (pa.y - pb.y) * t};
      if (!std::isfinite(t) || w == pa.xy() || w == pb.xy()) continue;
      ins[{part.network, part.feature, part.part}].push_back({i - part.begin, w, pa.z});
    }
  }
  insert_points(networks, ins);
}

// Lakes that touch (a shared point, a vertex on the other's shore, crossing shores) or
// overlap (a vertex strictly inside the other) are one water body: a shared shore vertex
// cannot have two levels, and the tile gave it the first lake's, which left the other's
// shore off its level with no word. Each such group takes its lowest level, with a
// warning naming them. The features' lake points must hold their levels (write_heights).
// Returns whether a level changed.
bool merge_touching_lakes(NetworkParts& net, const std::vector<NetworkData>& networks,
                          std::vector<Lake>& lakes, std::vector<std::string>* warnings) {
  const auto L = static_cast<std::uint32_t>(lakes.size());
  if (L < 2) return false;
  std::vector<std::uint32_t> parent(L);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  const auto unite = [&](std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> lake_of;  // (network, feature)
  for (std::uint32_t l = 0; l < L; ++l) lake_of[{lakes[l].network, lakes[l].feature}] = l;
  // Contact points: every lake vertex, and where shores meet between vertices.
  std::map<std::pair<double, double>, std::uint32_t> at;  // position -> a lake there
  const auto touch = [&](Vec2 p, std::uint32_t l) {
    if (const auto [it, fresh] = at.try_emplace({p.x, p.y}, l); !fresh) unite(it->second, l);
  };
  for (std::uint32_t l = 0; l < L; ++l)
    for (std::uint32_t p = lakes[l].first_part; p < lakes[l].end_part; ++p)
      for (std::uint32_t v = net.parts[p].begin; v < net.parts[p].end; ++v) touch(net.xyz[v].xy(), l);
  const Insertions contacts = junctions_between(
      part_segments(networks, [](NetworkClass c) { return c == NetworkClass::lake; }), networks,
      [](const Segment& s, const Segment& t) { return s.network != t.network || s.feature != t.feature; });
  for (const auto& [key, pts] : contacts) {
    const auto it = lake_of.find({std::get<0>(key), std::get<1>(key)});
    if (it != lake_of.end())
      for (const Insertion& i : pts) touch(i.p, it->second);
  }
  const LakeIndex index(lake_rings(net, lakes));
  for (std::uint32_t l = 0; l < L; ++l) {
    const NetworkPart& first = net.parts[lakes[l].first_part];
    if (first.end == first.begin) continue;
    if (const std::uint32_t o = index.lake_at(net.xyz[first.begin].xy(), l); o != kNone) unite(o, l);
  }
  std::map<std::uint32_t, std::vector<std::uint32_t>> groups;
  for (std::uint32_t l = 0; l < L; ++l) groups[find(l)].push_back(l);
  bool changed = false;
  for (const auto& [root, members] : groups) {
    double lo = lakes[members.front()].level, hi = lo;
    for (const std::uint32_t l : members)
      lo = std::min(lo, lakes[l].level), hi = std::max(hi, lakes[l].level);
    if (!(hi > lo)) continue;
    std::string names;
    for (const std::uint32_t l : members)
      names += fmt::format("{}{} feature {} ({:.3f} m)", names.empty() ? "" : ", ",
                           networks[lakes[l].network].input.name, lakes[l].fid, lakes[l].level);
    warnings->push_back(fmt::format(
        "lakes {} touch or overlap: one water body, all at the lowest level {:.3f} m", names, lo));
    for (const std::uint32_t l : members) {
      lakes[l].level = lo;
      for (std::uint32_t p = lakes[l].first_part; p < lakes[l].end_part; ++p)
        for (std::uint32_t v = net.parts[p].begin; v < net.parts[p].end; ++v) net.xyz[v].z = lo;
    }
    changed = true;
  }
  return changed;
}

// Writes the resolved z back into the features (vertex begin + i is point i).
void write_heights(const NetworkParts& net, std::vector<NetworkData>& networks) {
  for (const NetworkPart& part : net.parts) {
    FeaturePart& fp = networks[part.network].layer.features[part.feature].parts[part.part];
    for (std::uint32_t v = part.begin; v < part.end; ++v) fp.points[v - part.begin].z = net.xyz[v].z;
  }
}

}  // namespace

void prepare_network_heights(std::vector<NetworkData>& networks, const HeightSampler& sampler,
                             const RulesSection& rules, ConstructionReport* report) {
  ConstructionReport local;
  if (!report) report = &local;
  const auto junctions = insert_river_junctions(networks);
  NetworkParts net = gather_network_parts(networks, nullptr, /*keep_every_point=*/true);
  std::vector<Lake> lakes = resolve_network_heights(net, networks, sampler, &report->warnings);
  set_junction_heights(net, junctions);
  write_heights(net, networks);
  merge_touching_lakes(net, networks, lakes, &report->warnings);
  flatten_vertices_in_lakes(net, LakeIndex(lake_rings(net, lakes)), lakes);
  write_heights(net, networks);
  if (insert_shore_crossings(networks, rules)) {
    // The same parts with the shore crossings: lake vertices and river vertices inside
    // a lake are at a level again (the rest keep the z just written).
    net = gather_network_parts(networks, nullptr, /*keep_every_point=*/true);
    for (const NetworkPart& part : net.parts)
      if (part.cls == NetworkClass::lake)
        std::fill(net.lake.begin() + part.begin, net.lake.begin() + part.end, 1);
    flatten_vertices_in_lakes(net, LakeIndex(lake_rings(net, lakes)), lakes);
  }
  const RiverFlow flow = fix_rivers_on_features(net, networks, rules, report);
  for (const NetworkPart& part : net.parts)
    for (std::uint32_t v = part.begin; v < part.end; ++v)
      if (!std::isfinite(net.xyz[v].z))
        throw RuntimeError(fmt::format("network {} feature {} part {}: no height at ({}, {}) after sampling",
                                       networks[part.network].input.name, part.fid, part.part, net.xyz[v].x,
                                       net.xyz[v].y));
  write_heights(net, networks);
  if (rules.rivers_monotone == MonotoneRule::fix) insert_river_steps(net, flow, networks);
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
