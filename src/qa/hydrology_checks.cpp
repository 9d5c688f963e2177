// Hydrology of one tile: flat lakes, rivers not uphill, bridges, crossings of roads and
// railways with rivers at water level.
//
// A lake's level is the most frequent height among its vertices (lake levels are set
// exactly, so the level is repeated); every shore vertex (its links) and every interior
// vertex (qa/lake_regions.hpp) must have it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>

#include "qa/lake_regions.hpp"
#include "qa/tile_checks.hpp"

namespace tnm {
namespace {

// The most frequent value (smallest on ties) of a non-empty list.
double mode(std::vector<double> z) {
  std::sort(z.begin(), z.end());
  double best = z.front();
  std::size_t best_n = 0;
  for (std::size_t i = 0; i < z.size();) {
    std::size_t j = i;
    while (j < z.size() && z[j] == z[i]) ++j;
    if (j - i > best_n) {
      best_n = j - i;
      best = z[i];
    }
    i = j;
  }
  return best;
}

constexpr double kFlatSlack = 1e-6;  // m: lake levels are set exactly; this only absorbs printing

}  // namespace

std::vector<std::uint8_t> river_links_reversed(const TNModel& m, std::uint32_t network, std::size_t level,
                                               const QaRules& rules) {
  const CurveNetwork& net = m.networks[network];
  const LinkChains& ch = m.levels[level].chains[network];
  std::vector<std::uint8_t> reverse(ch.num_links(), 0);
  if (rules.flow == "digitized") return reverse;
  std::map<std::pair<std::int64_t, std::uint32_t>, std::vector<LinkId>> parts;
  for (LinkId l = 0; l < net.links.size() && l < ch.num_links(); ++l)
    if (ch.chain(l).size() >= 2 && ch.chain(l).front() != ch.chain(l).back())
      parts[{net.links[l].feature, net.links[l].part}].push_back(l);
  const auto& P = m.points;
  for (const auto& [key, links] : parts) {
    const bool down = P[ch.chain(links.front()).front()].z >= P[ch.chain(links.back()).back()].z;
    for (const LinkId l : links) reverse[l] = !down;
  }
  return reverse;
}

std::vector<std::uint8_t> fixed_heights(const TNModel& m) {
  const auto& P = m.points;
  std::vector<std::uint8_t> fixed(P.size(), 0);
  for (VertexId v = 0; v < P.size(); ++v) fixed[v] = (P.flags(v) & kPointLake) != 0;
  for (const Bridge& b : m.bridges)
    if (b.vertex < P.size()) fixed[b.vertex] = 1;
  return fixed;
}

namespace {

// The highest z each vertex of the rivers at `level` could take with every river link
// downhill: at a fixed height its own z, else the lowest ceiling of the vertices
// upstream of it (+inf where no fixed height is upstream). A rise into a fixed height
// from a vertex whose ceiling is below it cannot be fixed by any profile: the
// construction reports and leaves it, like a rise between two adjacent fixed heights
// (a confluence between a bridge low upstream and one higher downstream).
std::vector<double> river_ceilings(const TNModel& m, std::size_t level, const QaRules& rules,
                                   const std::vector<std::uint8_t>& fixed) {
  const auto& P = m.points;
  std::vector<double> ceiling(P.size(), std::numeric_limits<double>::infinity());
  std::vector<std::vector<VertexId>> down(P.size());
  using Entry = std::pair<double, VertexId>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
    if (m.networks[n].cls != NetworkClass::river) continue;
    const LinkChains& ch = m.levels[level].chains[n];
    const std::vector<std::uint8_t> reverse = river_links_reversed(m, n, level, rules);
    for (LinkId l = 0; l < ch.num_links(); ++l) {
      const auto c = ch.chain(l);
      for (std::size_t i = 0; i + 1 < c.size(); ++i) {
        const VertexId a = reverse[l] ? c[i + 1] : c[i], b = reverse[l] ? c[i] : c[i + 1];
        down[a].push_back(b);
        for (const VertexId v : {a, b})
          if (fixed[v] && ceiling[v] != P[v].z) {
            ceiling[v] = P[v].z;
            queue.push({ceiling[v], v});
          }
      }
    }
  }
  // Lowest first, as Dijkstra's algorithm with min for sum: each value is final when popped.
  while (!queue.empty()) {
    const auto [c, v] = queue.top();
    queue.pop();
    if (c != ceiling[v]) continue;
    for (const VertexId w : down[v])
      if (!fixed[w] && c < ceiling[w]) {
        ceiling[w] = c;
        queue.push({c, w});
      }
  }
  return ceiling;
}

void check_rivers(const TNModel& m, const std::string& tile, const QaRules& rules, QaReport& r) {
  QaHydrology& hy = r.hydrology;
  const std::size_t nlev = m.levels.size();
  if (hy.uphill_after.size() < nlev) hy.uphill_after.resize(nlev, 0);
  const auto& P = m.points;
  const QaSeverity sev = rules.monotone == "fix" ? QaSeverity::fail : QaSeverity::warn;
  const std::vector<std::uint8_t> fixed = fixed_heights(m);
  const std::vector<double> ceiling =
      nlev ? river_ceilings(m, nlev - 1, rules, fixed) : std::vector<double>{};
  for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
    const CurveNetwork& net = m.networks[n];
    if (net.cls != NetworkClass::river) continue;
    hy.river_links += net.links.size();
    for (std::size_t k = 0; k < nlev; ++k) {
      const LinkChains& ch = m.levels[k].chains[n];
      const std::vector<std::uint8_t> reverse = river_links_reversed(m, n, k, rules);
      for (LinkId l = 0; l < ch.num_links(); ++l) {
        const auto c = ch.chain(l);
        if (c.size() < 2) continue;
        std::vector<VertexId> seq(c.begin(), c.end());
        if (reverse[l]) std::reverse(seq.begin(), seq.end());
        std::uint64_t steps = 0;
        double rise = 0;
        std::size_t at = 0;
        for (std::size_t i = 0; i + 1 < seq.size(); ++i) {
          const double d = P[seq[i + 1]].z - P[seq[i]].z;
          if (d <= 0) continue;
          ++steps;
          if (d > rise) {
            rise = d;
            at = i + 1;
          }
        }
        hy.uphill_after[k] += steps;
        if (!steps || k + 1 != nlev) continue;
        ++hy.uphill_links;
        hy.uphill_max_rise = std::max(hy.uphill_max_rise, rise);
        const Vec3& p = P[seq[at]];
        // Construction leaves a rise into a fixed height (lake level, bridge water)
        // from a lower fixed one, next to it or upstream, and warns; say so, since the
        // fix is then in the data, not the run (what the construction guarantees to
        // report and leave: a warning).
        const bool pinned = fixed[seq[at]] && ceiling[seq[at - 1]] < p.z;
        r.findings.add(
            QaFinding::make(
                "river_uphill", pinned ? QaSeverity::warn : sev,
                fmt::format("tile {}: river {} link {} (feature {}) runs uphill downstream: {} step(s), "
                            "the largest +{:.3f} m to {:.3f} m at ({:.3f}, {:.3f}){}",
                            tile, net.name, l, net.links[l].feature, steps, rise, p.z, p.x, p.y,
                            pinned ? " into a fixed height above a lower one upstream (lake or bridge water "
                                     "levels)"
                                   : ""))
                .on_tile(tile)
                .on_level(static_cast<int>(k))
                .on_link(net.name, l, net.links[l].feature)
                .at(p.x, p.y)
                .with_value(rise));
      }
    }
  }
}

void check_lakes(const TNModel& m, const std::string& tile, LakeState& lakes, QaReport& r) {
  QaHydrology& hy = r.hydrology;
  if (m.levels.empty()) return;
  const Level& fin = m.finest();
  const auto& P = m.points;
  std::vector<std::uint8_t> on_lake_link(P.size(), 0);
  for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
    const CurveNetwork& net = m.networks[n];
    if (net.cls != NetworkClass::lake) continue;
    hy.lake_links += net.links.size();
    const LinkChains& ch = fin.chains[n];
    for (LinkId l = 0; l < ch.num_links(); ++l) {
      const auto c = ch.chain(l);
      if (c.empty()) continue;
      std::vector<double> z;
      for (const VertexId v : c) {
        on_lake_link[v] = 1;
        z.push_back(P[v].z);
      }
      auto& piece = lakes.shores[{net.name, net.links[l].feature}].emplace_back();
      for (const VertexId v : c) piece.push_back(P[v].xy());
      const double level = mode(z);
      double dev = 0;
      VertexId worst = c.front();
      for (const VertexId v : c)
        if (std::abs(P[v].z - level) > dev) {
          dev = std::abs(P[v].z - level);
          worst = v;
        }
      const std::int64_t fid = net.links[l].feature;
      hy.lake_max_deviation = std::max(hy.lake_max_deviation, dev);
      if (dev > kFlatSlack) {
        ++hy.lakes_not_flat;
        r.findings.add(
            QaFinding::fail(
                "lake_flat",
                fmt::format("tile {}: lake {} link {} (feature {}) is not flat: a shore vertex at "
                            "{:.3f} m, {:+.3f} m from the lake level {:.3f} m, at ({:.3f}, {:.3f})",
                            tile, net.name, l, fid, P[worst].z, P[worst].z - level, level, P[worst].x,
                            P[worst].y))
                .on_tile(tile)
                .on_level(static_cast<int>(m.levels.size() - 1))
                .on_link(net.name, l, fid)
                .at(P[worst].x, P[worst].y)
                .with_value(dev));
      }
      // The same lake, cut into several tiles, has one level.
      const auto [it, fresh] = lakes.levels.try_emplace({net.name, fid}, level, tile);
      if (!fresh && std::abs(it->second.first - level) > kFlatSlack && dev <= kFlatSlack) {
        ++hy.lakes_not_flat;
        hy.lake_max_deviation = std::max(hy.lake_max_deviation, std::abs(it->second.first - level));
        r.findings.add(
            QaFinding::fail(
                "lake_flat",
                fmt::format("tile {}: lake {} feature {} is at {:.3f} m here but at {:.3f} m in tile {}",
                            tile, net.name, fid, level, it->second.first, it->second.second))
                .on_tile(tile)
                .on_level(static_cast<int>(m.levels.size() - 1))
                .on_link(net.name, l, fid)
                .at(P[c.front()].x, P[c.front()].y)
                .with_value(std::abs(it->second.first - level)));
      }
    }
  }

  // Interior regions of the finest level (qa/lake_regions.hpp): the shore is checked
  // with its link above, the vertices inside here: every vertex of the region's
  // triangles (tile border and corner vertices and rivers inside a lake are at its
  // level too), except those of roads and other networks, which may keep heights of
  // their own across a lake (a causeway).
  std::vector<std::uint8_t> own_height(P.size(), 0);
  for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
    const NetworkClass cls = m.networks[n].cls;
    if (cls == NetworkClass::lake || cls == NetworkClass::river) continue;
    for (const VertexId v : fin.chains[n].vertices) {
      own_height[v] = 1;
      if (P.flags(v) & kPointBorder) lakes.own_height_on_borders.insert({P[v].x, P[v].y});
    }
  }
  const LakeRegions lr = find_lake_regions(m, m.levels.size() - 1);
  const Mesh& mesh = fin.mesh;
  std::vector<std::vector<VertexId>> verts(lr.count);
  for (TriangleId t = 0; t < mesh.num_triangles(); ++t)
    if (lr.region[t] != kNone)
      for (int i = 0; i < 3; ++i) {
        const VertexId v = mesh.vertex(t, i);
        if (!own_height[v] || on_lake_link[v]) verts[lr.region[t]].push_back(v);
      }
  for (auto& vs : verts) {
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
    // Only a region with a lake sample of its own (not on the shore) is surely water:
    // one of shore and border vertices alone may be an island that a tile border
    // crosses, whose border vertices have the island's heights.
    const bool water = std::any_of(
        vs.begin(), vs.end(), [&](VertexId v) { return (P.flags(v) & kPointLake) != 0 && !on_lake_link[v]; });
    if (!water)
      std::erase_if(vs, [&](VertexId v) { return (P.flags(v) & kPointLake) == 0 && !on_lake_link[v]; });
    else
      for (const VertexId v : vs)
        if ((P.flags(v) & kPointLake) != 0 && !on_lake_link[v]) {
          lakes.water.push_back({tile, P[v].xy(), static_cast<int>(m.levels.size() - 1)});
          break;
        }
    if (std::all_of(vs.begin(), vs.end(), [&](VertexId v) { return on_lake_link[v] != 0; })) continue;
    ++hy.lake_regions;
    std::vector<double> z;
    for (const VertexId v : vs) z.push_back(P[v].z);
    const double level = mode(z);
    double dev = 0;
    VertexId worst = vs.front();
    for (const VertexId v : vs) {
      if (on_lake_link[v] || std::abs(P[v].z - level) <= kFlatSlack) continue;
      // A border vertex may be on a road of the neighbouring tile: decided at the end.
      if (P.flags(v) & kPointBorder) {
        lakes.border_off_level.push_back({tile, P[v], level, static_cast<int>(m.levels.size() - 1)});
        continue;
      }
      if (std::abs(P[v].z - level) > dev) {
        dev = std::abs(P[v].z - level);
        worst = v;
      }
    }
    hy.lake_max_deviation = std::max(hy.lake_max_deviation, dev);
    if (dev > kFlatSlack) {
      ++hy.lakes_not_flat;
      r.findings.add(
          QaFinding::fail("lake_flat",
                          fmt::format("tile {}: a lake interior is not flat: a vertex at {:.3f} m, "
                                      "{:+.3f} m from the lake level {:.3f} m, at ({:.3f}, {:.3f})",
                                      tile, P[worst].z, P[worst].z - level, level, P[worst].x, P[worst].y))
              .on_tile(tile)
              .on_level(static_cast<int>(m.levels.size() - 1))
              .at(P[worst].x, P[worst].y)
              .with_value(dev));
    }
  }
}

void check_bridges(const TNModel& m, const std::string& tile, QaReport& r) {
  QaHydrology& hy = r.hydrology;
  const auto& P = m.points;
  std::vector<VertexId> bridge_vertices;
  for (const Bridge& b : m.bridges) {
    bridge_vertices.push_back(b.vertex);
    ++hy.bridges_total;
    const bool ok_ids = b.upper_network < m.networks.size() && b.lower_network < m.networks.size() &&
                        b.vertex < P.size() && b.upper_node < m.networks[b.upper_network].nodes.size() &&
                        b.lower_node < m.networks[b.lower_network].nodes.size();
    if (!ok_ids) {
      r.findings.add(
          QaFinding::fail(
              "bridge_heights",
              fmt::format("tile {}: a bridge refers to a network, node or vertex the tile lacks", tile))
              .on_tile(tile));
      continue;
    }
    const CurveNetwork &up = m.networks[b.upper_network], &lo = m.networks[b.lower_network];
    const Vec3& p = P[b.vertex];
    if (hy.bridges.size() < 10000)
      hy.bridges.push_back(
          {tile, up.name, lo.name, b.upper_node, b.lower_node, p.x, p.y, b.deck_z, b.water_z});
    std::vector<std::string> problems;
    if (b.deck_z < b.water_z)
      problems.push_back(fmt::format("deck {:.3f} m is below the water {:.3f} m", b.deck_z, b.water_z));
    if (std::abs(p.z - b.water_z) > kFlatSlack)
      problems.push_back(
          fmt::format("the terrain vertex is at {:.3f} m, not the water {:.3f} m", p.z, b.water_z));
    const Node& un = up.nodes[b.upper_node];
    if (!un.has_own_z || std::abs(un.own_z - b.deck_z) > kFlatSlack)
      problems.push_back(
          fmt::format("{} node {} carries {} instead of the deck {:.3f} m", up.name, b.upper_node,
                      un.has_own_z ? fmt::format("{:.3f} m", un.own_z) : std::string("no own z"), b.deck_z));
    if (un.vertex != b.vertex || lo.nodes[b.lower_node].vertex != b.vertex)
      problems.push_back("its nodes are not at its vertex");
    for (const std::string& s : problems)
      r.findings.add(
          QaFinding::fail("bridge_heights",
                          fmt::format("tile {}: bridge of {} node {} over {} node {} at ({:.3f}, {:.3f}): {}",
                                      tile, up.name, b.upper_node, lo.name, b.lower_node, p.x, p.y, s))
              .on_tile(tile)
              .on_network(up.name)
              .at(p.x, p.y)
              .with_value(b.deck_z - b.water_z));
  }
  std::sort(bridge_vertices.begin(), bridge_vertices.end());

  // Road and rail nodes on a river node without a bridge: the road is at water level.
  std::vector<std::pair<VertexId, std::uint32_t>> river_nodes;  // vertex, network
  for (std::uint32_t n = 0; n < m.networks.size(); ++n)
    if (m.networks[n].cls == NetworkClass::river)
      for (const Node& nd : m.networks[n].nodes) river_nodes.push_back({nd.vertex, n});
  std::sort(river_nodes.begin(), river_nodes.end());
  for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
    const CurveNetwork& net = m.networks[n];
    if (net.cls != NetworkClass::road && net.cls != NetworkClass::rail) continue;
    for (const Node& nd : net.nodes) {
      if (nd.kind == NodeKind::border) continue;
      auto it = std::lower_bound(river_nodes.begin(), river_nodes.end(), std::pair{nd.vertex, 0u});
      if (it == river_nodes.end() || it->first != nd.vertex) continue;
      if (std::binary_search(bridge_vertices.begin(), bridge_vertices.end(), nd.vertex)) continue;
      ++hy.crossings_without_bridge;
      const Vec3& p = P[nd.vertex];
      r.findings.add(
          QaFinding::fail("crossing_without_bridge",
                          fmt::format("tile {}: {} {} node {} meets {} at ({:.3f}, {:.3f}) at water level "
                                      "{:.3f} m without a bridge (add a bridge rule [{}, river])",
                                      tile, to_string(net.cls), net.name, nd.id, m.networks[it->second].name,
                                      p.x, p.y, p.z, to_string(net.cls)))
              .on_tile(tile)
              .on_level(static_cast<int>(m.levels.size()) - 1)
              .on_network(net.name)
              .at(p.x, p.y)
              .with_value(p.z));
    }
  }
}

}  // namespace

namespace {

// Whether p is strictly inside the closed rings the polylines make (even-odd, half-open
// in y; on a segment: no).
bool inside_shores(const std::vector<std::vector<Vec2>>& pieces, Vec2 p) {
  bool in = false;
  for (const auto& piece : pieces)
    for (std::size_t i = 0; i + 1 < piece.size(); ++i) {
      const Vec2 a = piece[i], b = piece[i + 1];
      if ((a.y > p.y) == (b.y > p.y)) {
        if (a.y == p.y && b.y == p.y && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x)) return false;
        continue;
      }
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (x == p.x) return false;
      if (x > p.x) in = !in;
    }
  return in;
}

// Closed rings: every polyline end is shared by an even number of polyline ends.
bool closed_rings(const std::vector<std::vector<Vec2>>& pieces) {
  std::map<std::pair<double, double>, int> degree;
  for (const auto& piece : pieces)
    if (piece.size() >= 2)
      ++degree[{piece.front().x, piece.front().y}], ++degree[{piece.back().x, piece.back().y}];
  return std::all_of(degree.begin(), degree.end(), [](const auto& d) { return d.second % 2 == 0; });
}

void check_water(const LakeState& lakes, QaReport& r) {
  struct Shore {
    const std::vector<std::vector<Vec2>>* pieces;
    Box2 box;
  };
  std::vector<Shore> shores;
  std::vector<Box2> open;  // shores that are no closed rings: samples near them undecided
  for (const auto& [key, pieces] : lakes.shores) {
    Box2 box;
    for (const auto& piece : pieces)
      for (const Vec2& q : piece) box.expand(q.x, q.y);
    if (closed_rings(pieces))
      shores.push_back({&pieces, box});
    else
      open.push_back(box);
  }
  QaHydrology& hy = r.hydrology;
  std::set<std::string> reported;
  for (const LakeState::WaterSample& w : lakes.water) {
    if (std::any_of(open.begin(), open.end(), [&](const Box2& b) { return b.contains(w.at.x, w.at.y); })) {
      ++hy.water_undecided;
      continue;
    }
    ++hy.water_tested;
    const bool in_water = std::any_of(shores.begin(), shores.end(), [&](const Shore& s) {
      return s.box.contains(w.at.x, w.at.y) && inside_shores(*s.pieces, w.at);
    });
    if (in_water) continue;
    ++hy.water_outside;
    if (!reported.insert(w.tile).second) continue;
    r.findings.add(
        QaFinding::fail("lake_water", fmt::format("tile {}: a lake interior lies outside every lake's water "
                                                  "(an island set to the lake level?): a lake sample at "
                                                  "({:.3f}, {:.3f})",
                                                  w.tile, w.at.x, w.at.y))
            .on_tile(w.tile)
            .on_level(w.finest)
            .at(w.at.x, w.at.y));
  }
}

}  // namespace

void finish_lake_checks(const LakeState& lakes, QaReport& r) {
  check_water(lakes, r);
  QaHydrology& hy = r.hydrology;
  // The worst vertex per tile, in tile order of arrival.
  std::vector<std::string> order;
  std::map<std::string, const LakeState::Pending*> worst;
  for (const LakeState::Pending& p : lakes.border_off_level) {
    if (lakes.own_height_on_borders.count({p.at.x, p.at.y})) continue;  // a causeway along a border
    const auto [it, fresh] = worst.try_emplace(p.tile, &p);
    if (fresh)
      order.push_back(p.tile);
    else if (std::abs(p.at.z - p.level) > std::abs(it->second->at.z - it->second->level))
      it->second = &p;
  }
  for (const std::string& tile : order) {
    const LakeState::Pending& p = *worst.at(tile);
    const double dev = std::abs(p.at.z - p.level);
    ++hy.lakes_not_flat;
    hy.lake_max_deviation = std::max(hy.lake_max_deviation, dev);
    r.findings.add(
        QaFinding::fail("lake_flat", fmt::format("tile {}: a lake interior is not flat: a tile border vertex "
                                                 "at {:.3f} m, {:+.3f} m from the lake level {:.3f} m, at "
                                                 "({:.3f}, {:.3f})",
                                                 tile, p.at.z, p.at.z - p.level, p.level, p.at.x, p.at.y))
            .on_tile(tile)
            .on_level(p.finest)
            .at(p.at.x, p.at.y)
            .with_value(dev));
  }
}

void check_hydrology(const TNModel& m, const std::string& tile, const QaRules& rules, LakeState& lakes,
                     QaReport& r) {
  r.hydrology.monotone_rule = rules.monotone;
  r.hydrology.flow = rules.flow;
  check_rivers(m, tile, rules, r);
  check_lakes(m, tile, lakes, r);
  check_bridges(m, tile, r);
}

}  // namespace tnm
