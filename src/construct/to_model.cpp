#include "construct/to_model.hpp"

#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tnm {

TNModel to_model(const WorkPoints& points, const CdtResult& cdt, Topology&& topo, const std::string& crs_wkt,
                 ConstructionReport&& report) {
  TNModel model;
  model.crs_wkt = crs_wkt;
  std::vector<VertexId> final_of(points.xyz.size(), kNone);
  std::size_t count = 0;
  for (std::size_t i = 0; i < points.xyz.size(); ++i) count += points.flags[i] != 0;
  model.points.reserve(count);
  for (std::size_t i = 0; i < points.xyz.size(); ++i)
    if (points.flags[i] != 0) final_of[i] = model.points.add(points.xyz[i], points.flags[i]);

  // Canonical triangles: rotated to their smallest id, then ordered by (a, b, c) with a
  // counting sort on a (linear) and a short sort within each bucket.
  const std::size_t nt = cdt.triangles.size();
  std::vector<std::array<VertexId, 3>> tris(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    std::array<VertexId, 3> v{};
    for (int k = 0; k < 3; ++k) {
      v[k] = final_of[cdt.triangles[t][k]];
      if (v[k] == kNone)
        throw RuntimeError(fmt::format("construct: triangle {} uses a vertex that is not output", t));
    }
    const int m = v[0] < v[1] ? (v[0] < v[2] ? 0 : 2) : (v[1] < v[2] ? 1 : 2);
    tris[t] = {v[m], v[(m + 1) % 3], v[(m + 2) % 3]};
  }
  std::vector<std::uint32_t> start(count + 1, 0);
  for (const auto& t : tris) ++start[t[0] + 1];
  for (std::size_t i = 1; i <= count; ++i) start[i] += start[i - 1];
  std::vector<std::array<VertexId, 3>> sorted(nt);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& t : tris) sorted[fill[t[0]]++] = t;
  }
  std::vector<std::array<VertexId, 3>>().swap(tris);
  for (std::size_t v = 0; v < count; ++v)
    std::sort(sorted.begin() + start[v], sorted.begin() + start[v + 1]);

  Level level;
  Mesh& mesh = level.mesh;
  mesh.reserve_triangles(nt);
  for (const auto& t : sorted) mesh.add_triangle(t[0], t[1], t[2]);
  std::vector<std::array<VertexId, 3>>().swap(sorted);
  mesh.build_twins();

  // Networks: chains, nodes and bridges in final ids; link edges flagged.
  const std::vector<HalfEdgeId> out = mesh.outgoing_half_edges();
  auto find_from = [&](VertexId a, VertexId b) -> HalfEdgeId {
    const HalfEdgeId h0 = out[a];
    HalfEdgeId h = h0;
    do {
      if (mesh.dest(h) == b) return h;
      h = mesh.next_around(h);
    } while (h != kNone && h != h0);
    return kNone;
  };
  level.chains.resize(topo.networks.size());
  for (std::size_t n = 0; n < topo.networks.size(); ++n) {
    CurveNetwork& cn = topo.networks[n];
    for (Node& node : cn.nodes) node.vertex = final_of[node.vertex];
    LinkChains& lc = topo.chains[n];
    for (VertexId& v : lc.vertices) v = final_of[v];
    const std::uint8_t flag = kEdgeConstrained | edge_flag(cn.cls);
    for (LinkId l = 0; l < lc.num_links(); ++l) {
      const auto c = lc.chain(l);
      for (std::size_t i = 0; i + 1 < c.size(); ++i) {
        HalfEdgeId h = find_from(c[i], c[i + 1]);
        if (h == kNone) h = find_from(c[i + 1], c[i]);
        if (h == kNone)
          throw RuntimeError(fmt::format("construct: network {} link {}: edge {}-{} is not in the mesh", cn.name, l,
                                         c[i], c[i + 1]));
        mesh.add_flags(h, flag);
        if (mesh.twin(h) != kNone) mesh.add_flags(mesh.twin(h), flag);
      }
    }
    level.chains[n] = std::move(lc);
  }
  for (Bridge& b : topo.bridges) b.vertex = final_of[b.vertex];
  level.tolerance = 0;
  model.networks = std::move(topo.networks);
  model.bridges = std::move(topo.bridges);
  model.levels.push_back(std::move(level));
  model.report = std::move(report);
  return model;
}

}  // namespace tnm
