#include "unit/decimate/test_models.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace tnm::test {
namespace {

struct Builder {
  const GridModelSpec& s;
  TNModel& m;
  std::set<std::pair<VertexId, VertexId>> edges;

  VertexId id(int c, int r) const { return grid_vertex(s, c, r); }
  bool has_edge(VertexId a, VertexId b) const { return edges.count({std::min(a, b), std::max(a, b)}) > 0; }

  void constrain(const std::vector<VertexId>& chain, NetworkClass cls) {
    auto& mesh = m.levels[0].mesh;
    std::set<std::pair<VertexId, VertexId>> want;
    for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
      if (!has_edge(chain[i], chain[i + 1])) throw std::logic_error("test link leaves the mesh edges");
      want.insert({std::min(chain[i], chain[i + 1]), std::max(chain[i], chain[i + 1])});
    }
    for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h) {
      const VertexId a = mesh.origin(h), b = mesh.dest(h);
      if (want.count({std::min(a, b), std::max(a, b)})) mesh.add_flags(h, kEdgeConstrained | edge_flag(cls));
    }
    for (VertexId v : chain) m.points.add_flags(v, kPointNetwork);
  }

  NodeId add_node(CurveNetwork& net, VertexId v, NodeKind kind) {
    for (const auto& n : net.nodes)
      if (n.vertex == v) return n.id;
    Node n;
    n.id = static_cast<NodeId>(net.nodes.size());
    n.vertex = v;
    n.kind = kind;
    net.nodes.push_back(n);
    m.points.add_flags(v, kPointNode);
    return n.id;
  }
};

// Splits a chain at the given vertices into links between nodes.
void add_links(Builder& b, std::size_t net_index, const std::vector<VertexId>& chain,
               const std::vector<std::pair<VertexId, NodeKind>>& cuts, LinkChains& chains) {
  CurveNetwork& net = b.m.networks[net_index];
  auto kind_of = [&](VertexId v) {
    for (const auto& [cv, k] : cuts)
      if (cv == v) return k;
    return NodeKind::end;
  };
  std::vector<VertexId> part{chain.front()};
  NodeId from = b.add_node(net, chain.front(), kind_of(chain.front()));
  for (std::size_t i = 1; i < chain.size(); ++i) {
    part.push_back(chain[i]);
    const bool cut = i + 1 == chain.size() || std::any_of(cuts.begin(), cuts.end(),
                                                          [&](const auto& c) { return c.first == chain[i]; });
    if (!cut) continue;
    const NodeId to = b.add_node(net, chain[i], kind_of(chain[i]));
    Link l;
    l.id = static_cast<LinkId>(net.links.size());
    l.from = from;
    l.to = to;
    l.feature = static_cast<std::int64_t>(net_index * 100 + net.links.size());
    net.links.push_back(l);
    chains.add_chain(part);
    part = {chain[i]};
    from = to;
  }
}

}  // namespace

GridModel make_grid_model(const GridModelSpec& spec) {
  GridModel out;
  out.spec = spec;
  TNModel& m = out.model;
  Grid g = fractal_grid(spec.cols, spec.rows, spec.spacing, spec.seed, spec.relief);
  const bool plane = spec.plane_x != 0 || spec.plane_y != 0;
  out.flat_z = 0.4 * spec.relief;
  for (int r = 0; r < spec.rows; ++r)
    for (int c = 0; c < spec.cols; ++c) {
      double& z = g.z[static_cast<std::size_t>(r) * spec.cols + c];
      if (plane) z = spec.plane_x * (c * spec.spacing) + spec.plane_y * (r * spec.spacing) + 10;
      if (spec.flat_west_half && c < spec.cols / 2) z = out.flat_z;
    }
  for (int r = 0; r < spec.rows; ++r)
    for (int c = 0; c < spec.cols; ++c) {
      std::uint8_t f = kPointTerrain;
      const bool bx = c == 0 || c == spec.cols - 1, by = r == 0 || r == spec.rows - 1;
      if (bx || by) f |= kPointBorder;
      if (bx && by) f |= kPointCorner;
      Vec3 q = g.post(c, r);
      q.y = r * (spec.spacing * spec.stretch_y);
      m.points.add(q, f);
    }
  m.levels.emplace_back();
  Mesh& mesh = m.levels[0].mesh;
  Builder b{spec, m, {}};
  auto tri = [&](VertexId a, VertexId bb, VertexId c) {
    mesh.add_triangle(a, bb, c);
    for (auto [x, y] : {std::pair{a, bb}, std::pair{bb, c}, std::pair{c, a}})
      b.edges.insert({std::min(x, y), std::max(x, y)});
  };
  for (int r = 0; r + 1 < spec.rows; ++r)
    for (int c = 0; c + 1 < spec.cols; ++c) {
      const VertexId v00 = b.id(c, r), v10 = b.id(c + 1, r), v01 = b.id(c, r + 1), v11 = b.id(c + 1, r + 1);
      if (!spec.alternate_diagonals || (c + r) % 2 == 0) {
        tri(v00, v10, v11);
        tri(v00, v11, v01);
      } else {
        tri(v00, v10, v01);
        tri(v10, v11, v01);
      }
    }
  mesh.build_twins();
  if (spec.lattice) {
    m.lattice.cols = spec.cols;
    m.lattice.rows = spec.rows;
    for (int rr = 0; rr < spec.rows; ++rr)
      for (int c = 0; c < spec.cols; ++c) m.lattice.vertex.push_back(b.id(c, rr));
  }
  if (!spec.networks) return out;

  Rng rng(spec.seed * 7919u + 13);
  const int cols = spec.cols, rows = spec.rows;
  auto zref = [&](VertexId v) -> double& { return m.points[v].z; };

  // River: west to east, one vertex per column, inside a band around the middle row.
  const int band_lo = static_cast<int>(rows * 0.4), band_hi = static_cast<int>(rows * 0.6);
  std::vector<int> river_row(cols);
  std::vector<VertexId> river;
  int r = rows / 2;
  for (int c = 0; c < cols; ++c) {
    if (c > 0) {
      std::vector<int> options{r};
      if (r + 1 <= band_hi && b.has_edge(b.id(c - 1, r), b.id(c, r + 1))) options.push_back(r + 1);
      if (r - 1 >= band_lo && b.has_edge(b.id(c - 1, r), b.id(c, r - 1))) options.push_back(r - 1);
      r = options[rng.next() % options.size()];
    }
    river_row[c] = r;
    river.push_back(b.id(c, r));
  }
  for (std::size_t i = 1; i < river.size(); ++i)
    zref(river[i]) = std::min(zref(river[i]), zref(river[i - 1]));

  // Tributary: from the north down to the river, columns 0.6..0.85.
  std::vector<VertexId> trib;
  VertexId junction = kNone;
  if (spec.tributary) {
    const int tc_lo = static_cast<int>(cols * 0.6), tc_hi = static_cast<int>(cols * 0.85);
    int tc = static_cast<int>(cols * 0.7), tr = static_cast<int>(rows * 0.9);
    trib.push_back(b.id(tc, tr));
    while (tr > river_row[tc]) {
      std::vector<int> options;
      for (int dc : {0, 1, -1}) {
        const int nc = tc + dc;
        if (nc < tc_lo || nc > tc_hi || tr - 1 < river_row[nc]) continue;
        if (b.has_edge(b.id(tc, tr), b.id(nc, tr - 1))) options.push_back(nc);
      }
      tc = options[rng.next() % options.size()];
      --tr;
      trib.push_back(b.id(tc, tr));
      if (tr == river_row[tc]) break;
    }
    junction = trib.back();
    const double zj = zref(junction);
    for (VertexId v : trib) zref(v) = std::max(zref(v), zj);
    for (std::size_t i = 1; i < trib.size(); ++i) zref(trib[i]) = std::min(zref(trib[i]), zref(trib[i - 1]));
  }

  // Road: a straight column crossing the river at one vertex (a bridge).
  const int rc = static_cast<int>(cols * 0.3);
  std::vector<VertexId> road;
  for (int rr = 0; rr < rows; ++rr) road.push_back(b.id(rc, rr));
  const VertexId bridge_v = b.id(rc, river_row[rc]);

  // Lake south of the river, ring and interior at one level: a rectangular ring, or the
  // staircase outline (grid edges) of the cells whose centres lie in a circle.
  const int lc0 = static_cast<int>(cols * 0.55), lc1 = static_cast<int>(cols * 0.8);
  const int lr0 = static_cast<int>(rows * 0.1), lr1 = static_cast<int>(rows * 0.3);
  std::vector<VertexId> ring;
  if (spec.lake) {
    auto in_lake = [&](int c, int rr) {
      if (c < lc0 || c >= lc1 || rr < lr0 || rr >= lr1) return false;
      if (!spec.round_lake) return true;
      const double cx = (lc0 + lc1) / 2.0, cy = (lr0 + lr1) / 2.0, rad = std::min(lc1 - lc0, lr1 - lr0) / 2.0;
      return std::hypot(c + 0.5 - cx, rr + 0.5 - cy) <= rad;
    };
    std::map<VertexId, VertexId> next;  // boundary edges with the lake on the left
    std::set<VertexId> posts;
    for (int rr = lr0; rr < lr1; ++rr)
      for (int c = lc0; c < lc1; ++c) {
        if (!in_lake(c, rr)) continue;
        for (VertexId v : {b.id(c, rr), b.id(c + 1, rr), b.id(c, rr + 1), b.id(c + 1, rr + 1)})
          posts.insert(v);
        if (!in_lake(c, rr - 1)) next[b.id(c, rr)] = b.id(c + 1, rr);
        if (!in_lake(c + 1, rr)) next[b.id(c + 1, rr)] = b.id(c + 1, rr + 1);
        if (!in_lake(c, rr + 1)) next[b.id(c + 1, rr + 1)] = b.id(c, rr + 1);
        if (!in_lake(c - 1, rr)) next[b.id(c, rr + 1)] = b.id(c, rr);
      }
    ring.push_back(next.begin()->first);
    do ring.push_back(next.at(ring.back()));
    while (ring.back() != ring.front());
    double lz = 1e300;
    for (VertexId v : posts) lz = std::min(lz, zref(v));
    for (VertexId v : posts) {
      zref(v) = lz;
      m.points.add_flags(v, kPointLake);
      out.lake_vertices.push_back(v);
    }
    out.lake_z = lz;
  }

  m.networks.resize(3);
  m.networks[0].name = "rivers";
  m.networks[0].cls = NetworkClass::river;
  m.networks[1].name = "lakes";
  m.networks[1].cls = NetworkClass::lake;
  m.networks[2].name = "roads";
  m.networks[2].cls = NetworkClass::road;
  out.river = 0;
  out.lake = 1;
  out.road = 2;
  m.levels[0].chains.resize(3);
  std::vector<std::pair<VertexId, NodeKind>> river_cuts{{bridge_v, NodeKind::bridge}};
  if (junction != kNone) river_cuts.push_back({junction, NodeKind::junction});
  add_links(b, 0, river, river_cuts, m.levels[0].chains[0]);
  b.constrain(river, NetworkClass::river);
  if (!trib.empty()) {
    add_links(b, 0, trib, {{junction, NodeKind::junction}}, m.levels[0].chains[0]);
    b.constrain(trib, NetworkClass::river);
  }
  if (!ring.empty()) {
    add_links(b, 1, ring, {}, m.levels[0].chains[1]);
    b.constrain(ring, NetworkClass::lake);
  }
  add_links(b, 2, road, {{bridge_v, NodeKind::bridge}}, m.levels[0].chains[2]);
  b.constrain(road, NetworkClass::road);

  Bridge br;
  br.upper_network = 2;
  br.lower_network = 0;
  br.vertex = bridge_v;
  for (const auto& n : m.networks[2].nodes)
    if (n.vertex == bridge_v) br.upper_node = n.id;
  for (const auto& n : m.networks[0].nodes)
    if (n.vertex == bridge_v) br.lower_node = n.id;
  br.water_z = zref(bridge_v);
  br.deck_z = br.water_z + 5;
  m.networks[2].nodes[br.upper_node].has_own_z = true;
  m.networks[2].nodes[br.upper_node].own_z = br.deck_z;
  m.bridges.push_back(br);
  return out;
}

}  // namespace tnm::test
