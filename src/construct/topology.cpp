#include "construct/topology.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "model/point_store.hpp"

namespace tnm {
namespace {

int class_rank(NetworkClass c) {
  switch (c) {
    case NetworkClass::lake: return 0;
    case NetworkClass::river: return 1;
    case NetworkClass::coast: return 2;
    case NetworkClass::rail: return 3;
    case NetworkClass::road: return 4;
    case NetworkClass::other: return 5;
  }
  return 5;
}

// One network's view of a vertex.
struct NetAtVertex {
  std::uint32_t network = 0;
  std::uint32_t count = 0;  // appearances on this network's parts
  double z = 0;             // this network's z here (first input appearance, else first)
  bool z_input = false;
  bool lake = false;
  bool open_end = false;    // an end of an open part
  bool clipped = false;     // that end was cut by the domain outline
  bool deck = false;        // upper network of a bridge here
  bool water = false;       // lower network of a bridge here
  NodeId node = kNone;
};

struct VertexGroup {
  std::uint32_t vertex = 0;
  std::uint32_t first = 0, count = 0;  // range in nets
  std::uint32_t appearances = 0;
  bool is_node = false;
  std::uint32_t first_pair = 0, pairs = 0;  // range in bridge pairs
};

struct Appearance {
  std::uint32_t vertex, part, pos;
};

bool is_bridge(const RulesSection& rules, NetworkClass upper, NetworkClass lower) {
  return std::find(rules.bridges.begin(), rules.bridges.end(), std::pair{upper, lower}) !=
         rules.bridges.end();
}

}  // namespace

std::size_t height_network(std::span<const NetworkClass> classes, const RulesSection& rules) {
  const std::size_t n = classes.size();
  if (n < 2) return 0;
  auto deck = [&](std::size_t a) {
    for (std::size_t b = 0; b < n; ++b) {
      if (b == a) continue;
      const std::size_t lo = std::min(a, b), hi = std::max(a, b);
      // build_topology's pairing: (earlier, later) is tried first, then the reverse.
      const bool fwd = is_bridge(rules, classes[lo], classes[hi]);
      if (fwd ? lo == a : (is_bridge(rules, classes[hi], classes[lo]) && hi == a)) return true;
    }
    return false;
  };
  std::size_t best = n;
  for (int pass = 0; pass < 2 && best == n; ++pass)
    for (std::size_t a = 0; a < n; ++a) {
      if (pass == 0 && deck(a)) continue;
      if (best == n || class_rank(classes[a]) < class_rank(classes[best])) best = a;
    }
  return best;
}

Topology build_topology(const NetworkParts& net, const CdtResult& cdt, const std::vector<NetworkData>& networks,
                        const RulesSection& rules, WorkPoints& points) {
  Topology topo;
  topo.networks.resize(networks.size());
  topo.chains.resize(networks.size());
  topo.link_part.resize(networks.size());
  for (std::size_t n = 0; n < networks.size(); ++n) {
    topo.networks[n].name = networks[n].input.name;
    topo.networks[n].cls = networks[n].input.cls;
    topo.networks[n].fields = networks[n].layer.fields;
  }
  const std::size_t P = net.parts.size();

  // Candidate z of every chain position.
  std::vector<std::uint32_t> offset(P + 1, 0);
  for (std::size_t c = 0; c < P; ++c) offset[c + 1] = offset[c] + static_cast<std::uint32_t>(cdt.chains[c].size());
  std::vector<double> cz(offset.back());
  std::vector<std::uint8_t> clake(offset.back());
  {
    std::vector<double> cum;
    std::vector<std::int64_t> prev_in, next_in;
    for (std::size_t c = 0; c < P; ++c) {
      const auto& ch = cdt.chains[c];
      const std::size_t m = ch.size();
      if (m == 0) continue;
      cum.assign(m, 0.0);
      prev_in.assign(m, -1);
      next_in.assign(m, -1);
      for (std::size_t k = 1; k < m; ++k) {
        const Vec3 &a = points.xyz[ch[k - 1].vertex], &b = points.xyz[ch[k].vertex];
        cum[k] = cum[k - 1] + std::hypot(b.x - a.x, b.y - a.y);
      }
      for (std::size_t k = 0; k < m; ++k)
        prev_in[k] = ch[k].input != kNone ? static_cast<std::int64_t>(k) : (k ? prev_in[k - 1] : -1);
      for (std::size_t k = m; k-- > 0;)
        next_in[k] = ch[k].input != kNone ? static_cast<std::int64_t>(k) : (k + 1 < m ? next_in[k + 1] : -1);
      for (std::size_t k = 0; k < m; ++k) {
        double& z = cz[offset[c] + k];
        std::uint8_t& lk = clake[offset[c] + k];
        if (ch[k].input != kNone) {
          z = net.xyz[ch[k].input].z;
          lk = net.lake[ch[k].input];
          continue;
        }
        std::int64_t a = prev_in[k], b = next_in[k];
        if (a < 0) a = b;
        if (b < 0) b = a;
        const double za = net.xyz[ch[a].input].z, zb = net.xyz[ch[b].input].z;
        const double span = cum[b] - cum[a];
        const double t = span > 0 ? (cum[k] - cum[a]) / span : 0.0;
        z = za + t * (zb - za);
        lk = net.lake[ch[a].input] && net.lake[ch[b].input];
      }
    }
  }

  // Appearances of vertices on parts (a ring's closing repeat excluded), grouped by vertex.
  std::vector<Appearance> app;
  for (std::uint32_t c = 0; c < P; ++c) {
    const std::size_t m = cdt.chains[c].size();
    const std::size_t last = net.parts[c].closed && m > 1 ? m - 1 : m;
    for (std::uint32_t k = 0; k < last; ++k) app.push_back({cdt.chains[c][k].vertex, c, k});
  }
  std::sort(app.begin(), app.end(), [](const Appearance& a, const Appearance& b) {
    return std::tie(a.vertex, a.part, a.pos) < std::tie(b.vertex, b.part, b.pos);
  });

  std::vector<VertexGroup> groups;
  std::vector<NetAtVertex> nets;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (upper, lower) indices into nets
  std::vector<NetworkClass> classes;
  auto bridge_rule = [&](NetworkClass upper, NetworkClass lower) { return is_bridge(rules, upper, lower); };
  for (std::size_t i = 0; i < app.size();) {
    std::size_t j = i;
    while (j < app.size() && app[j].vertex == app[i].vertex) ++j;
    VertexGroup g;
    g.vertex = app[i].vertex;
    g.first = static_cast<std::uint32_t>(nets.size());
    g.appearances = static_cast<std::uint32_t>(j - i);
    for (std::size_t k = i; k < j; ++k) {
      const NetworkPart& part = net.parts[app[k].part];
      const std::size_t m = cdt.chains[app[k].part].size();
      if (nets.size() == g.first || nets.back().network != part.network) {
        nets.push_back({});
        nets.back().network = part.network;
      }
      NetAtVertex& nv = nets.back();
      const std::uint32_t at = offset[app[k].part] + app[k].pos;
      const bool input = cdt.chains[app[k].part][app[k].pos].input != kNone;
      if (nv.count == 0 || (input && !nv.z_input)) {
        nv.z = cz[at];
        nv.z_input = input;
        nv.lake = clake[at] || part.cls == NetworkClass::lake;
      }
      ++nv.count;
      if (!part.closed && (app[k].pos == 0 || app[k].pos + 1 == m)) {
        nv.open_end = true;
        // A piece end on a tile's fixed border point is a border node too.
        nv.clipped |= (app[k].pos == 0 && part.clipped_start) || (app[k].pos + 1 == m && part.clipped_end) ||
                      (points.caller_fixed && (points.flags[app[k].vertex] & (kPointBorder | kPointCorner)) != 0);
      }
    }
    g.count = static_cast<std::uint32_t>(nets.size()) - g.first;
    g.is_node = g.appearances >= 2;
    g.first_pair = static_cast<std::uint32_t>(pairs.size());
    for (std::uint32_t a = g.first; a < g.first + g.count; ++a) {
      g.is_node |= nets[a].open_end;
      for (std::uint32_t b = a + 1; b < g.first + g.count; ++b) {
        const NetworkClass ca = networks[nets[a].network].input.cls, cb = networks[nets[b].network].input.cls;
        if (bridge_rule(ca, cb)) pairs.push_back({a, b});
        else if (bridge_rule(cb, ca)) pairs.push_back({b, a});
        else continue;
        nets[pairs.back().first].deck = true;
        nets[pairs.back().second].water = true;
      }
    }
    g.pairs = static_cast<std::uint32_t>(pairs.size()) - g.first_pair;

    // The vertex z: the best class among the networks that are not a bridge deck here.
    std::uint32_t best = g.first;
    if (g.count > 1) {
      classes.clear();
      for (std::uint32_t a = g.first; a < g.first + g.count; ++a)
        classes.push_back(networks[nets[a].network].input.cls);
      best += static_cast<std::uint32_t>(height_network(classes, rules));
    }
    // A fixed point (a tile's border or corner point, a locked point) keeps its own z:
    // its neighbour tile has the same point with that z, but maybe not this network.
    if (!points.caller_fixed || !(points.flags[g.vertex] & kFixedPointFlags)) points.xyz[g.vertex].z = nets[best].z;
    // A deck sampled from the terrain is the ground under the road, interpolated along
    // the road's segment, while the water is interpolated along the river's: the two
    // differ by the terrain's curvature, and a sampled deck may come out a little below
    // the water. Such a deck is lifted to the water. A deck the input gives (geometry or
    // attribute z) is kept as given; QA reports one below its water.
    for (std::uint32_t k = g.first_pair; k < g.first_pair + g.pairs; ++k) {
      NetAtVertex& up = nets[pairs[k].first];
      if (networks[up.network].input.z == ZSource::sample) up.z = std::max(up.z, points.xyz[g.vertex].z);
    }
    std::uint8_t fl = kPointNetwork;
    if (nets[best].lake) fl |= kPointLake;
    if (g.is_node) fl |= kPointNode;
    points.flags[g.vertex] |= fl;
    groups.push_back(g);
    i = j;
  }

  auto group_of = [&](std::uint32_t vertex) -> VertexGroup& {
    auto it = std::lower_bound(groups.begin(), groups.end(), vertex,
                               [](const VertexGroup& g, std::uint32_t v) { return g.vertex < v; });
    return *it;
  };
  auto net_at = [&](VertexGroup& g, std::uint32_t network) -> NetAtVertex& {
    for (std::uint32_t a = g.first; a < g.first + g.count; ++a)
      if (nets[a].network == network) return nets[a];
    return nets[g.first];  // unreachable: every chain vertex has its network in the group
  };
  auto node_of = [&](VertexGroup& g, std::uint32_t network) -> NodeId {
    NetAtVertex& nv = net_at(g, network);
    if (nv.node != kNone) return nv.node;
    CurveNetwork& cn = topo.networks[network];
    Node node;
    node.id = static_cast<NodeId>(cn.nodes.size());
    node.vertex = g.vertex;
    if (nv.deck || nv.water) node.kind = NodeKind::bridge;
    else if (g.count >= 2) node.kind = NodeKind::crossing;
    else if (nv.count >= 2) node.kind = NodeKind::junction;
    else node.kind = nv.clipped ? NodeKind::border : NodeKind::end;
    if (nv.deck) {
      node.has_own_z = true;
      node.own_z = nv.z;
    }
    if (node.kind == NodeKind::crossing || node.kind == NodeKind::bridge) ++topo.crossings;
    if (node.kind == NodeKind::junction) ++topo.junctions;
    cn.nodes.push_back(node);
    nv.node = node.id;
    return node.id;
  };

  std::vector<VertexId> run;
  for (std::uint32_t c = 0; c < P; ++c) {
    const auto& ch = cdt.chains[c];
    const std::size_t m = ch.size();
    if (m < 2) continue;
    const NetworkPart& part = net.parts[c];
    const std::uint32_t n = part.network;
    auto emit = [&](const std::vector<VertexId>& verts) {
      CurveNetwork& cn = topo.networks[n];
      Link link;
      link.id = static_cast<LinkId>(cn.links.size());
      link.from = node_of(group_of(verts.front()), n);
      link.to = node_of(group_of(verts.back()), n);
      link.feature = part.fid;
      link.part = part.part;
      link.values = networks[n].layer.features[part.feature].values;
      cn.links.push_back(std::move(link));
      topo.chains[n].add_chain(verts);
      topo.link_part[n].push_back(c);
    };
    // Positions in walking order: an open part from its start; a ring from its first
    // node round to it again.
    std::size_t start = 0;
    const std::size_t len = part.closed ? m - 1 : m;  // distinct positions
    if (part.closed) {
      start = len;
      for (std::size_t k = 0; k < len; ++k)
        if (group_of(ch[k].vertex).is_node) { start = k; break; }
      if (start == len) {  // no node on the ring: one closed link, an end node at its start
        VertexGroup& g0 = group_of(ch[0].vertex);
        g0.is_node = true;
        points.flags[g0.vertex] |= kPointNode;
        start = 0;
      }
    }
    run.clear();
    const std::size_t steps = part.closed ? len : m - 1;
    run.push_back(ch[start].vertex);
    for (std::size_t s = 1; s <= steps; ++s) {
      const VertexId v = ch[(start + s) % (part.closed ? len : m)].vertex;
      run.push_back(v);
      if (group_of(v).is_node) {
        emit(run);
        run.assign(1, v);
      }
    }
  }

  for (const VertexGroup& g : groups)
    for (std::uint32_t k = g.first_pair; k < g.first_pair + g.pairs; ++k) {
      const NetAtVertex &up = nets[pairs[k].first], &low = nets[pairs[k].second];
      Bridge b;
      b.upper_network = up.network;
      b.upper_node = up.node;
      b.lower_network = low.network;
      b.lower_node = low.node;
      b.vertex = g.vertex;
      b.deck_z = up.z;
      b.water_z = points.xyz[g.vertex].z;
      topo.bridges.push_back(b);
    }
  return topo;
}

}  // namespace tnm
