#include "model/checks.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include <fmt/format.h>

#include "model/predicates.hpp"

namespace tnm {
namespace {

std::uint64_t edge_key(VertexId a, VertexId b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

}  // namespace

std::vector<std::string> check_mesh(const Mesh& mesh, const PointStore& points) {
  std::vector<std::string> problems;
  auto report = [&](std::string s) {
    if (problems.size() < 50) problems.push_back(std::move(s));
  };
  const std::size_t nh = mesh.num_half_edges();
  std::unordered_set<std::uint64_t> directed;
  directed.reserve(nh);
  std::size_t undirected_edges = 0;
  for (HalfEdgeId h = 0; h < nh; ++h) {
    const VertexId a = mesh.origin(h), b = mesh.dest(h);
    if (a >= points.size()) { report(fmt::format("half-edge {}: vertex {} out of range", h, a)); continue; }
    if (a == b) report(fmt::format("half-edge {}: zero-length edge at vertex {}", h, a));
    const std::uint64_t dk = (static_cast<std::uint64_t>(a) << 32) | b;
    if (!directed.insert(dk).second) report(fmt::format("edge {}->{} appears twice (duplicate edge)", a, b));
    const HalfEdgeId t = mesh.twin(h);
    if (t == kNone) {
      ++undirected_edges;
      continue;
    }
    if (t >= nh || mesh.twin(t) != h) { report(fmt::format("half-edge {}: twin {} is not symmetric", h, t)); continue; }
    if (mesh.origin(t) != b || mesh.dest(t) != a) report(fmt::format("half-edge {}: twin {} is not the reversed edge", h, t));
    if (h < t) ++undirected_edges;
  }
  for (TriangleId t = 0; t < mesh.num_triangles(); ++t) {
    const VertexId a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
    if (a >= points.size() || b >= points.size() || c >= points.size()) continue;
    const int o = orient2d(points[a].xy(), points[b].xy(), points[c].xy());
    if (o <= 0) report(fmt::format("triangle {} ({},{},{}) is {}", t, a, b, c, o == 0 ? "degenerate" : "clockwise"));
  }
  // Manifold fans: the number of boundary half-edges out of a vertex is <= 1.
  std::vector<std::uint32_t> used(points.size(), 0), boundary_out(points.size(), 0);
  for (HalfEdgeId h = 0; h < nh; ++h) {
    if (mesh.origin(h) >= points.size()) continue;
    used[mesh.origin(h)] = 1;
    if (mesh.is_boundary(h)) ++boundary_out[mesh.origin(h)];
  }
  std::size_t nv = 0;
  for (std::size_t v = 0; v < used.size(); ++v) {
    nv += used[v];
    if (boundary_out[v] > 1) report(fmt::format("vertex {} is non-manifold ({} boundary fans)", v, boundary_out[v]));
  }
  if (mesh.num_triangles() > 0) {
    const long long euler = static_cast<long long>(nv) - static_cast<long long>(undirected_edges) +
                            static_cast<long long>(mesh.num_triangles());
    if (euler != 1) report(fmt::format("Euler characteristic V-E+F = {}-{}+{} = {} (expected 1, a disk)",
                                       nv, undirected_edges, mesh.num_triangles(), euler));
  }
  return problems;
}

std::vector<std::string> check_links(const TNModel& model, std::size_t level) {
  std::vector<std::string> problems;
  auto report = [&](std::string s) {
    if (problems.size() < 50) problems.push_back(std::move(s));
  };
  const Level& lv = model.levels.at(level);
  std::unordered_set<std::uint64_t> constrained;
  for (HalfEdgeId h = 0; h < lv.mesh.num_half_edges(); ++h)
    if (lv.mesh.is_constrained(h)) constrained.insert(edge_key(lv.mesh.origin(h), lv.mesh.dest(h)));
  std::unordered_set<std::uint64_t> any_edge;
  for (HalfEdgeId h = 0; h < lv.mesh.num_half_edges(); ++h)
    any_edge.insert(edge_key(lv.mesh.origin(h), lv.mesh.dest(h)));
  if (lv.chains.size() != model.networks.size())
    report(fmt::format("level {}: {} chain sets for {} networks", level, lv.chains.size(), model.networks.size()));
  for (std::size_t n = 0; n < std::min(lv.chains.size(), model.networks.size()); ++n) {
    const auto& net = model.networks[n];
    const auto& ch = lv.chains[n];
    if (ch.num_links() != net.links.size()) {
      report(fmt::format("level {} network {}: {} chains for {} links", level, net.name, ch.num_links(), net.links.size()));
      continue;
    }
    for (const auto& link : net.links) {
      const auto c = ch.chain(link.id);
      if (c.size() < 2) { report(fmt::format("level {} {} link {}: chain has {} vertices", level, net.name, link.id, c.size())); continue; }
      if (net.nodes.at(link.from).vertex != c.front())
        report(fmt::format("level {} {} link {}: starts at vertex {}, not at node {}", level, net.name, link.id, c.front(), link.from));
      if (net.nodes.at(link.to).vertex != c.back())
        report(fmt::format("level {} {} link {}: ends at vertex {}, not at node {}", level, net.name, link.id, c.back(), link.to));
      for (std::size_t i = 0; i + 1 < c.size(); ++i) {
        const auto k = edge_key(c[i], c[i + 1]);
        if (!any_edge.count(k))
          report(fmt::format("level {} {} link {}: {}-{} is not a mesh edge", level, net.name, link.id, c[i], c[i + 1]));
        else if (!constrained.count(k))
          report(fmt::format("level {} {} link {}: edge {}-{} is not constrained", level, net.name, link.id, c[i], c[i + 1]));
      }
    }
  }
  return problems;
}

std::vector<std::string> check_link_crossings(const TNModel& model, std::size_t level) {
  struct Seg { VertexId a, b; std::size_t net; LinkId link; };
  std::vector<Seg> segs;
  const Level& lv = model.levels.at(level);
  for (std::size_t n = 0; n < lv.chains.size(); ++n)
    for (LinkId l = 0; l < lv.chains[n].num_links(); ++l) {
      const auto c = lv.chains[n].chain(l);
      for (std::size_t i = 0; i + 1 < c.size(); ++i) segs.push_back({c[i], c[i + 1], n, l});
    }
  std::vector<std::string> problems;
  const auto& P = model.points;
  for (std::size_t i = 0; i < segs.size(); ++i)
    for (std::size_t j = i + 1; j < segs.size(); ++j) {
      const Seg &s = segs[i], &t = segs[j];
      // The same undirected edge used by two links is a shared edge, not a crossing.
      if (edge_key(s.a, s.b) == edge_key(t.a, t.b)) continue;
      const bool share = s.a == t.a || s.a == t.b || s.b == t.a || s.b == t.b;
      if (share) {
        // Sharing a vertex is fine unless the segments overlap collinearly.
        const VertexId common = (s.a == t.a || s.a == t.b) ? s.a : s.b;
        const VertexId so = s.a == common ? s.b : s.a, to = t.a == common ? t.b : t.a;
        const Vec2 c = P[common].xy(), p = P[so].xy(), q = P[to].xy();
        if (orient2d(c, p, q) == 0 && ((p.x - c.x) * (q.x - c.x) + (p.y - c.y) * (q.y - c.y)) > 0)
          problems.push_back(fmt::format("level {}: links {}/{} and {}/{} overlap at vertex {}", level,
                                         model.networks[s.net].name, s.link, model.networks[t.net].name, t.link, common));
        continue;
      }
      if (segments_intersect(P[s.a].xy(), P[s.b].xy(), P[t.a].xy(), P[t.b].xy()))
        problems.push_back(fmt::format("level {}: link {}/{} edge {}-{} crosses link {}/{} edge {}-{}", level,
                                       model.networks[s.net].name, s.link, s.a, s.b,
                                       model.networks[t.net].name, t.link, t.a, t.b));
      if (problems.size() >= 50) return problems;
    }
  return problems;
}

VerticalError measure_vertical_error(const Mesh& mesh, const PointStore& points,
                                     std::span<const Vec3> samples) {
  VerticalError out;
  const std::size_t nt = mesh.num_triangles();
  if (nt == 0) { out.outside = samples.size(); return out; }
  Box2 box;
  for (TriangleId t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) box.expand(points[mesh.vertex(t, i)].x, points[mesh.vertex(t, i)].y);
  const double cells = std::max<double>(1.0, static_cast<double>(nt));
  const double aspect = std::max(box.width(), 1e-9) / std::max(box.height(), 1e-9);
  const int nx = std::clamp(static_cast<int>(std::sqrt(cells * aspect)), 1, 4096);
  const int ny = std::clamp(static_cast<int>(cells / nx), 1, 4096);
  const double cw = std::max(box.width(), 1e-9) / nx, chh = std::max(box.height(), 1e-9) / ny;
  auto cx = [&](double x) { return std::clamp(static_cast<int>((x - box.min_x) / cw), 0, nx - 1); };
  auto cy = [&](double y) { return std::clamp(static_cast<int>((y - box.min_y) / chh), 0, ny - 1); };
  // Triangles by the cells their boxes overlap (compressed rows), each cell's list in
  // ascending triangle order: counted, then filled backwards from each cell's end
  // (no second offset array: for a million triangles every array is fresh memory).
  const std::size_t ncells = static_cast<std::size_t>(nx) * ny;
  std::vector<std::uint32_t> start;
  start.reserve(ncells + 1);
  start.assign(ncells + 1, 0);
  std::vector<TriangleId> items;
  auto for_cells = [&](TriangleId t, auto&& f) {
    Box2 tb;
    for (int i = 0; i < 3; ++i) tb.expand(points[mesh.vertex(t, i)].x, points[mesh.vertex(t, i)].y);
    for (int y = cy(tb.min_y); y <= cy(tb.max_y); ++y)
      for (int x = cx(tb.min_x); x <= cx(tb.max_x); ++x) f(static_cast<std::size_t>(y) * nx + x);
  };
  for (TriangleId t = 0; t < nt; ++t) for_cells(t, [&](std::size_t c) { ++start[c]; });
  for (std::size_t i = 1; i < ncells; ++i) start[i] += start[i - 1];
  const std::uint32_t total = start[ncells - 1];
  items.reserve(total);
  items.resize(total);
  for (TriangleId t = static_cast<TriangleId>(nt); t-- > 0;)
    for_cells(t, [&](std::size_t c) { items[--start[c]] = t; });
  start[ncells] = total;
  double sum2 = 0;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const Vec3 p = samples[s];
    const std::size_t c = static_cast<std::size_t>(cy(p.y)) * nx + cx(p.x);
    bool found = false;
    double best_z = 0;
    for (std::uint32_t i = start[c]; i < start[c + 1] && !found; ++i) {
      const TriangleId t = items[i];
      const Vec3 &a = points[mesh.vertex(t, 0)], &b = points[mesh.vertex(t, 1)], &d = points[mesh.vertex(t, 2)];
      const double det = (b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y);
      if (det == 0) continue;
      const double l1 = ((p.x - a.x) * (d.y - a.y) - (d.x - a.x) * (p.y - a.y)) / det;
      const double l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
      const double l0 = 1 - l1 - l2;
      const double eps = -1e-9;
      if (l0 >= eps && l1 >= eps && l2 >= eps) {
        found = true;
        best_z = l0 * a.z + l1 * b.z + l2 * d.z;
      }
    }
    if (!found) { ++out.outside; continue; }
    const double e = std::abs(p.z - best_z);
    sum2 += e * e;
    ++out.count;
    if (e > out.max || out.worst == kNone) { out.max = std::max(out.max, e); out.worst = s; }
  }
  out.rmse = out.count ? std::sqrt(sum2 / out.count) : 0;
  return out;
}

}  // namespace tnm
