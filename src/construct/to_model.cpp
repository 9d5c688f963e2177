#include "construct/to_model.hpp"

#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tnm {
namespace {

// Half-edges grouped by origin vertex (compressed rows), built in linear time.
struct HalfEdgesByOrigin {
  std::vector<std::uint32_t> start;  // vertex v's half-edges: order[start[v], start[v+1])
  std::vector<HalfEdgeId> order;

  explicit HalfEdgesByOrigin(const Mesh& mesh, std::size_t vertices) : start(vertices + 1, 0) {
    const std::size_t nh = mesh.num_half_edges();
    for (HalfEdgeId h = 0; h < nh; ++h) ++start[mesh.origin(h) + 1];
    for (std::size_t v = 1; v <= vertices; ++v) start[v] += start[v - 1];
    order.resize(nh);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (HalfEdgeId h = 0; h < nh; ++h) order[fill[mesh.origin(h)]++] = h;
  }
  // The half-edge a->b, or kNone.
  HalfEdgeId find(const Mesh& mesh, VertexId a, VertexId b) const {
    for (std::uint32_t k = start[a]; k < start[a + 1]; ++k)
      if (mesh.dest(order[k]) == b) return order[k];
    return kNone;
  }
};

// The same twins as Mesh::build_twins (an edge's two half-edges, opposite ways), in
// O(n) from the per-vertex fans instead of an O(n log n) sort over all half-edges:
// on a million-post tile the sort cost as much as the whole raster triangulation.
// Throws RuntimeError for an edge used twice in one direction (a non-manifold mesh).
void assign_twins(Mesh& mesh, const HalfEdgesByOrigin& by_origin) {
  auto& twin = mesh.twin_array();
  std::fill(twin.begin(), twin.end(), kNone);
  const std::size_t vertices = by_origin.start.size() - 1;
  for (VertexId a = 0; a < vertices; ++a)
    for (std::uint32_t k = by_origin.start[a]; k < by_origin.start[a + 1]; ++k) {
      const HalfEdgeId h = by_origin.order[k];
      const VertexId b = mesh.dest(h);
      for (std::uint32_t j = k + 1; j < by_origin.start[a + 1]; ++j)
        if (mesh.dest(by_origin.order[j]) == b)
          throw RuntimeError(fmt::format("mesh: edge {}-{} is non-manifold (used twice in one direction)",
                                         std::min(a, b), std::max(a, b)));
      if (twin[h] != kNone) continue;
      const HalfEdgeId t = by_origin.find(mesh, b, a);
      if (t != kNone) {
        twin[h] = t;
        twin[t] = h;
      }
    }
}

}  // namespace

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
  // counting sort on a (linear) and a short sort within each bucket, written straight
  // into the mesh arrays.
  const std::size_t nt = cdt.triangles.size();
  auto canonical = [&](std::size_t t) {
    std::array<VertexId, 3> v{};
    for (int k = 0; k < 3; ++k) {
      v[k] = final_of[cdt.triangles[t][k]];
      if (v[k] == kNone)
        throw RuntimeError(fmt::format("construct: triangle {} uses a vertex that is not output", t));
    }
    const int m = v[0] < v[1] ? (v[0] < v[2] ? 0 : 2) : (v[1] < v[2] ? 1 : 2);
    return std::array<VertexId, 3>{v[m], v[(m + 1) % 3], v[(m + 2) % 3]};
  };
  std::vector<std::uint32_t> start(count + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) ++start[canonical(t)[0] + 1];
  for (std::size_t i = 1; i <= count; ++i) start[i] += start[i - 1];
  Level level;
  Mesh& mesh = level.mesh;
  auto& origin = mesh.origin_array();
  origin.resize(3 * nt);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t) {
      const auto v = canonical(t);
      std::copy(v.begin(), v.end(), origin.begin() + 3 * fill[v[0]]++);
    }
  }
  // Within a bucket (a vertex's few triangles) an insertion sort on (b, c).
  for (std::size_t v = 0; v < count; ++v)
    for (std::uint32_t i = start[v] + 1; i < start[v + 1]; ++i)
      for (std::uint32_t j = i; j > start[v]; --j) {
        VertexId* p = origin.data() + 3 * (j - 1);
        VertexId* q = p + 3;
        if (std::pair{p[1], p[2]} <= std::pair{q[1], q[2]}) break;
        std::swap(p[1], q[1]);
        std::swap(p[2], q[2]);
      }
  std::vector<std::uint32_t>().swap(start);
  mesh.twin_array().assign(3 * nt, kNone);
  mesh.flag_array().assign(3 * nt, 0);
  const HalfEdgesByOrigin by_origin(mesh, count);
  assign_twins(mesh, by_origin);

  // Networks: chains, nodes and bridges in final ids; link edges flagged.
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
        HalfEdgeId h = by_origin.find(mesh, c[i], c[i + 1]);
        if (h == kNone) h = by_origin.find(mesh, c[i + 1], c[i]);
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
