// Topology of one tile's networks at every level: nodes and links present, links that
// are edge paths, crossings and self-intersections.
//
// Crossings are found two ways. Geometrically: every pair of link segments whose
// bounding boxes meet is tested with the exact predicate (model/predicates.hpp), the
// segments bucketed in a uniform grid and each pair tested once, in the cell holding the
// lower-left corner of their boxes' overlap. And at shared vertices: in a triangulation
// two edge paths can only meet at vertices, so a crossing there is two links passing
// through one vertex with their directions alternating around it (A, B, A, B), where
// neither network has a node. Links that touch or run along each other are not
// crossings.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "model/predicates.hpp"
#include "qa/tile_checks.hpp"

namespace tnm {
namespace {

std::uint64_t edge_key(VertexId a, VertexId b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

struct Seg {
  VertexId a, b;
  std::uint32_t net;
  LinkId link;
  std::uint32_t pos;  // index of a in the chain
};

struct LevelLinks {
  const TNModel& m;
  const std::string& tile;
  int level;
  QaReport& r;

  void add(const char* check, std::uint32_t net, LinkId link, double x, double y, std::string msg) {
    const auto& n = m.networks[net];
    r.findings.add(QaFinding::fail(check, std::move(msg))
                       .on_tile(tile)
                       .on_level(level)
                       .on_link(n.name, link, link < n.links.size() ? n.links[link].feature : -1)
                       .at(x, y));
  }
  std::string name(std::uint32_t net, LinkId link) const {
    const auto& n = m.networks[net];
    const std::int64_t f = link < n.links.size() ? n.links[link].feature : -1;
    return fmt::format("{} link {} (feature {})", n.name, link, f);
  }
};

// Direction angle of the segment from v to w.
double angle(const PointStore& P, VertexId v, VertexId w) {
  return std::atan2(P[w].y - P[v].y, P[w].x - P[v].x);
}

// Whether angle t lies strictly inside the counter-clockwise arc from a0 to a1.
bool in_arc(double a0, double a1, double t) {
  const double two_pi = 2 * M_PI;
  auto norm = [&](double v) {
    v = std::fmod(v - a0, two_pi);
    return v < 0 ? v + two_pi : v;
  };
  const double e = norm(a1), u = norm(t);
  return u > 0 && u < e;
}

}  // namespace

void check_link_topology(const TNModel& m, const std::string& tile, QaReport& r) {
  const std::size_t nlev = m.levels.size();
  const auto& P = m.points;
  if (r.crossings.size() < nlev) r.crossings.resize(nlev, 0);
  if (r.self_intersections.size() < nlev) r.self_intersections.resize(nlev, 0);
  if (r.not_edge_paths.size() < nlev) r.not_edge_paths.resize(nlev, 0);
  if (r.networks.size() < m.networks.size()) r.networks.resize(m.networks.size());

  // Node vertices per network, sorted, for "is there a node here".
  std::vector<std::vector<VertexId>> node_vertices(m.networks.size());
  for (std::size_t n = 0; n < m.networks.size(); ++n) {
    for (const Node& nd : m.networks[n].nodes) node_vertices[n].push_back(nd.vertex);
    std::sort(node_vertices[n].begin(), node_vertices[n].end());
  }
  auto is_node = [&](std::uint32_t n, VertexId v) {
    return std::binary_search(node_vertices[n].begin(), node_vertices[n].end(), v);
  };

  for (std::size_t k = 0; k < nlev; ++k) {
    const Level& lv = m.levels[k];
    const Mesh& mesh = lv.mesh;
    LevelLinks out{m, tile, static_cast<int>(k), r};
    std::vector<std::uint8_t> used(P.size(), 0);
    for (const VertexId v : mesh.origins())
      if (v < used.size()) used[v] = 1;
    // Undirected edges of the mesh, sorted, with "constrained on either side".
    std::vector<std::pair<std::uint64_t, bool>> edges;
    edges.reserve(mesh.num_half_edges());
    for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h)
      edges.push_back({edge_key(mesh.origin(h), mesh.dest(h)), mesh.is_constrained(h)});
    std::sort(edges.begin(), edges.end());
    auto edge_state = [&](VertexId a, VertexId b) {  // 0 no edge, 1 unconstrained, 2 constrained
      const std::uint64_t key = edge_key(a, b);
      auto it = std::lower_bound(edges.begin(), edges.end(), std::pair{key, false});
      int s = 0;
      for (; it != edges.end() && it->first == key; ++it) s = std::max(s, it->second ? 2 : 1);
      return s;
    };

    // Counts and edge paths.
    std::vector<Seg> segs;
    for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
      const CurveNetwork& net = m.networks[n];
      QaNetwork& qn = r.networks[n];
      qn.name = net.name;
      qn.cls = to_string(net.cls);
      if (qn.levels.size() < nlev) qn.levels.resize(nlev);
      QaNetworkLevel& ql = qn.levels[k];
      ql.level = static_cast<int>(k);
      ql.nodes += net.nodes.size();
      ql.links += net.links.size();
      std::uint64_t missing_nodes = 0, missing_links = 0;
      NodeId first_node = kNone;
      LinkId first_link = kNone;
      for (const Node& nd : net.nodes) {
        const bool present = nd.vertex < used.size() && used[nd.vertex];
        ql.nodes_present += present;
        if (!present && missing_nodes++ == 0) first_node = nd.id;
      }
      const LinkChains* ch = n < lv.chains.size() ? &lv.chains[n] : nullptr;
      if (ch) ql.link_vertices += ch->vertices.size();
      for (LinkId l = 0; l < net.links.size(); ++l) {
        const bool present =
            ch && l < ch->num_links() && ch->chain(l).size() >= 2 &&
            std::all_of(ch->chain(l).begin(), ch->chain(l).end(), [&](VertexId v) { return used[v]; });
        ql.links_present += present;
        if (!present && missing_links++ == 0) first_link = l;
      }
      if (missing_nodes || missing_links) {
        double x = NAN, y = NAN;
        if (first_node != kNone && net.nodes[first_node].vertex < P.size()) {
          x = P[net.nodes[first_node].vertex].x;
          y = P[net.nodes[first_node].vertex].y;
        }
        r.findings.add(
            QaFinding::fail(
                "link_counts",
                fmt::format("tile {} level {}: network {}: {} of {} nodes and {} of {} links are not "
                            "in the level (first: node {}, link {})",
                            tile, k, net.name, missing_nodes, net.nodes.size(), missing_links,
                            net.links.size(), first_node == kNone ? "-" : std::to_string(first_node),
                            first_link == kNone ? "-" : std::to_string(first_link)))
                .on_tile(tile)
                .on_level(static_cast<int>(k))
                .on_link(net.name, first_link == kNone ? -1 : static_cast<std::int64_t>(first_link), -1)
                .at(x, y)
                .with_value(static_cast<double>(missing_nodes + missing_links)));
      }
      if (!ch) continue;
      for (LinkId l = 0; l < ch->num_links() && l < net.links.size(); ++l) {
        const auto c = ch->chain(l);
        const Link& link = net.links[l];
        std::string bad;
        double bx = NAN, by = NAN;
        if (c.size() < 2) {
          bad = fmt::format("chain has {} vertex(es)", c.size());
        } else if (net.nodes.at(link.from).vertex != c.front() || net.nodes.at(link.to).vertex != c.back()) {
          bad = fmt::format("chain runs {}..{}, its nodes {} and {} are at vertices {} and {}", c.front(),
                            c.back(), link.from, link.to, net.nodes.at(link.from).vertex,
                            net.nodes.at(link.to).vertex);
          bx = P[c.front()].x;
          by = P[c.front()].y;
        } else {
          for (std::size_t i = 0; i + 1 < c.size(); ++i) {
            const int s = edge_state(c[i], c[i + 1]);
            if (s == 2) continue;
            bx = 0.5 * (P[c[i]].x + P[c[i + 1]].x);
            by = 0.5 * (P[c[i]].y + P[c[i + 1]].y);
            bad = fmt::format("{}-{} is {}", c[i], c[i + 1],
                              s == 0 ? "not a mesh edge" : "an unconstrained edge");
            break;
          }
        }
        if (!bad.empty()) {
          ++r.not_edge_paths[k];
          out.add("link_edge_path", n, l, bx, by,
                  fmt::format("tile {} level {}: {} is not an edge path: {}{}", tile, k, out.name(n, l), bad,
                              std::isnan(bx) ? "" : fmt::format(" at ({:.3f}, {:.3f})", bx, by)));
        }
        for (std::size_t i = 0; i + 1 < c.size(); ++i)
          segs.push_back({c[i], c[i + 1], n, l, static_cast<std::uint32_t>(i)});
      }
    }

    auto closed = [&](const Seg& s) {
      const auto c = lv.chains[s.net].chain(s.link);
      return c.size() > 2 && c.front() == c.back();
    };
    auto chain_len = [&](const Seg& s) { return lv.chains[s.net].chain(s.link).size(); };
    auto report_crossing = [&](const Seg& s, const Seg& t, double x, double y, const std::string& how) {
      if (s.net == t.net && s.link == t.link) {
        ++r.self_intersections[k];
        out.add("link_self_intersection", s.net, s.link, x, y,
                fmt::format("tile {} level {}: {} {} itself at ({:.3f}, {:.3f})", tile, k,
                            out.name(s.net, s.link), how, x, y));
      } else {
        ++r.crossings[k];
        out.add("link_crossing", s.net, s.link, x, y,
                fmt::format("tile {} level {}: {} {} {} at ({:.3f}, {:.3f}) without a node", tile, k,
                            out.name(s.net, s.link), how, out.name(t.net, t.link), x, y));
      }
    };

    // Geometric test over a grid of segment boxes.
    if (segs.size() >= 2) {
      Box2 box;
      for (const Seg& s : segs) {
        box.expand(P[s.a].x, P[s.a].y);
        box.expand(P[s.b].x, P[s.b].y);
      }
      const double w = std::max(box.width(), 1e-9), h = std::max(box.height(), 1e-9);
      const double cells = static_cast<double>(segs.size());
      const int nx = std::clamp(static_cast<int>(std::sqrt(cells * w / h)), 1, 2048);
      const int ny = std::clamp(static_cast<int>(cells / nx), 1, 2048);
      const double cw = w / nx, chh = h / ny;
      auto cx = [&](double x) { return std::clamp(static_cast<int>((x - box.min_x) / cw), 0, nx - 1); };
      auto cy = [&](double y) { return std::clamp(static_cast<int>((y - box.min_y) / chh), 0, ny - 1); };
      auto seg_box = [&](const Seg& s) {
        Box2 b;
        b.expand(P[s.a].x, P[s.a].y);
        b.expand(P[s.b].x, P[s.b].y);
        return b;
      };
      std::vector<std::uint32_t> start(static_cast<std::size_t>(nx) * ny + 1, 0);
      std::vector<std::uint32_t> items;
      for (int pass = 0; pass < 2; ++pass) {
        std::vector<std::uint32_t> fill;
        if (pass == 1) {
          for (std::size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
          items.resize(start.back());
          fill.assign(start.begin(), start.end() - 1);
        }
        for (std::uint32_t i = 0; i < segs.size(); ++i) {
          const Box2 b = seg_box(segs[i]);
          for (int y = cy(b.min_y); y <= cy(b.max_y); ++y)
            for (int x = cx(b.min_x); x <= cx(b.max_x); ++x) {
              const std::size_t c = static_cast<std::size_t>(y) * nx + x;
              if (pass == 0)
                ++start[c + 1];
              else
                items[fill[c]++] = i;
            }
        }
      }
      for (std::size_t c = 0; c + 1 < start.size(); ++c)
        for (std::uint32_t ii = start[c]; ii < start[c + 1]; ++ii)
          for (std::uint32_t jj = ii + 1; jj < start[c + 1]; ++jj) {
            const Seg &s = segs[items[ii]], &t = segs[items[jj]];
            const Box2 bs = seg_box(s), bt = seg_box(t);
            if (!bs.intersects(bt)) continue;
            // Test the pair only in the cell of the overlap's lower-left corner.
            const std::size_t home = static_cast<std::size_t>(cy(std::max(bs.min_y, bt.min_y))) * nx +
                                     cx(std::max(bs.min_x, bt.min_x));
            if (home != c) continue;
            const bool same_link = s.net == t.net && s.link == t.link;
            if (edge_key(s.a, s.b) == edge_key(t.a, t.b)) {
              // One edge used by two links is shared, not crossed; by one link twice, a revisit.
              if (same_link)
                report_crossing(s, t, 0.5 * (P[s.a].x + P[s.b].x), 0.5 * (P[s.a].y + P[s.b].y),
                                "runs twice along");
              continue;
            }
            const bool share = s.a == t.a || s.a == t.b || s.b == t.a || s.b == t.b;
            if (share) {
              const VertexId common = (s.a == t.a || s.a == t.b) ? s.a : s.b;
              const VertexId so = s.a == common ? s.b : s.a, to = t.a == common ? t.b : t.a;
              const Vec2 cc = P[common].xy(), p = P[so].xy(), q = P[to].xy();
              if (orient2d(cc, p, q) == 0 && ((p.x - cc.x) * (q.x - cc.x) + (p.y - cc.y) * (q.y - cc.y)) > 0)
                report_crossing(s, t, cc.x, cc.y, "overlaps");
              continue;
            }
            if (!segments_intersect(P[s.a].xy(), P[s.b].xy(), P[t.a].xy(), P[t.b].xy())) continue;
            // The crossing point (for the report only).
            const Vec2 p = P[s.a].xy(), q = P[s.b].xy(), u = P[t.a].xy(), v = P[t.b].xy();
            const double d = (q.x - p.x) * (v.y - u.y) - (q.y - p.y) * (v.x - u.x);
            double x = p.x, y = p.y;
            if (d != 0) {
              const double tt = ((u.x - p.x) * (v.y - u.y) - (u.y - p.y) * (v.x - u.x)) / d;
              x = p.x + tt * (q.x - p.x);
              y = p.y + tt * (q.y - p.y);
            }
            report_crossing(s, t, x, y,
                            orient2d(p, q, u) == 0 && orient2d(p, q, v) == 0 ? "overlaps" : "crosses");
          }
    }

    // Shared vertices: revisits and crossings at a vertex without a node.
    struct Occ {
      VertexId v;
      std::uint32_t net;
      LinkId link;
      std::uint32_t pos;
    };
    std::vector<Occ> occ;
    for (std::uint32_t n = 0; n < lv.chains.size() && n < m.networks.size(); ++n)
      for (LinkId l = 0; l < lv.chains[n].num_links(); ++l) {
        const auto c = lv.chains[n].chain(l);
        for (std::uint32_t i = 0; i < c.size(); ++i) occ.push_back({c[i], n, l, i});
      }
    std::sort(occ.begin(), occ.end(), [](const Occ& a, const Occ& b) {
      return std::tie(a.v, a.net, a.link, a.pos) < std::tie(b.v, b.net, b.link, b.pos);
    });
    for (std::size_t i = 0; i < occ.size();) {
      std::size_t j = i;
      while (j < occ.size() && occ[j].v == occ[i].v) ++j;
      for (std::size_t a = i; a < j; ++a)
        for (std::size_t b = a + 1; b < j; ++b) {
          const Occ &A = occ[a], &B = occ[b];
          const auto ca = lv.chains[A.net].chain(A.link), cb = lv.chains[B.net].chain(B.link);
          const VertexId v = A.v;
          const Seg sa{v, v, A.net, A.link, A.pos}, sb{v, v, B.net, B.link, B.pos};
          if (A.net == B.net && A.link == B.link) {
            const bool ring_closure = closed(sa) && A.pos == 0 && B.pos + 1 == chain_len(sa);
            if (!ring_closure) report_crossing(sa, sb, P[v].x, P[v].y, "revisits");
            continue;
          }
          if (is_node(A.net, v) || is_node(B.net, v)) continue;
          const bool a_end = A.pos == 0 || A.pos + 1 == ca.size(),
                     b_end = B.pos == 0 || B.pos + 1 == cb.size();
          if (a_end || b_end) continue;
          const VertexId a0 = ca[A.pos - 1], a1 = ca[A.pos + 1], b0 = cb[B.pos - 1], b1 = cb[B.pos + 1];
          if (a0 == b0 || a0 == b1 || a1 == b0 || a1 == b1) continue;  // they share an edge: touching
          const double t0 = angle(P, v, a0), t1 = angle(P, v, a1);
          const double u0 = angle(P, v, b0), u1 = angle(P, v, b1);
          if (u0 == t0 || u0 == t1 || u1 == t0 || u1 == t1) continue;
          if (in_arc(t0, t1, u0) != in_arc(t0, t1, u1)) report_crossing(sa, sb, P[v].x, P[v].y, "crosses");
        }
      i = j;
    }
  }

  for (QaNetwork& qn : r.networks) {
    qn.equal_across_levels = true;
    for (const QaNetworkLevel& l : qn.levels)
      if (l.nodes_present != qn.levels.back().nodes_present ||
          l.links_present != qn.levels.back().links_present)
        qn.equal_across_levels = false;
  }
}

}  // namespace tnm
