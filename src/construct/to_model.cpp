#include "construct/to_model.hpp"

#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tnm {
namespace {

// The "up" half-edges (origin < dest) grouped by origin (compressed rows), built in
// linear time. Every edge with two half-edges has exactly one up half-edge, so this
// index finds every twin at half the memory of indexing all half-edges; the few
// boundary half-edges that run down (origin > dest) are kept aside in `lonely`.
struct EdgeIndex {
  std::vector<std::uint32_t> start;  // vertex u's up half-edges: order[start[u], start[u+1])
  std::vector<HalfEdgeId> order;
  struct Lonely {
    std::uint64_t key;  // (dest << 32) | origin: the edge's (min, max)
    HalfEdgeId h;
    bool operator<(const Lonely& o) const { return key != o.key ? key < o.key : h < o.h; }
  };
  std::vector<Lonely> lonely;  // down half-edges without an up twin, sorted

  // Reuses `buffer` (any contents, any size) for the row offsets.
  EdgeIndex(const Mesh& mesh, std::size_t vertices, std::vector<std::uint32_t>&& buffer) : start(std::move(buffer)) {
    const std::size_t nh = mesh.num_half_edges();
    start.assign(vertices + 1, 0);
    std::size_t up = 0;
    for (HalfEdgeId h = 0; h < nh; ++h)
      if (mesh.origin(h) < mesh.dest(h)) ++start[mesh.origin(h)], ++up;
    for (std::size_t v = 1; v < vertices; ++v) start[v] += start[v - 1];
    order.reserve(up);
    order.resize(up);
    // Filled backwards from each row's end: rows in ascending half-edge order, and no
    // second offset array.
    for (HalfEdgeId h = static_cast<HalfEdgeId>(nh); h-- > 0;)
      if (mesh.origin(h) < mesh.dest(h)) order[--start[mesh.origin(h)]] = h;
    start[vertices] = static_cast<std::uint32_t>(up);
  }
  // The up half-edge u->v (u < v), or kNone.
  HalfEdgeId find_up(const Mesh& mesh, VertexId u, VertexId v) const {
    for (std::uint32_t k = start[u]; k < start[u + 1]; ++k)
      if (mesh.dest(order[k]) == v) return order[k];
    return kNone;
  }
  // The down half-edge of edge (u, v), u < v, that has no twin, or kNone.
  HalfEdgeId find_lonely(VertexId u, VertexId v) const {
    const std::uint64_t key = (static_cast<std::uint64_t>(u) << 32) | v;
    const auto it = std::lower_bound(lonely.begin(), lonely.end(), Lonely{key, 0});
    return it != lonely.end() && it->key == key ? it->h : kNone;
  }
  // A half-edge of edge (a, b): a->b if the mesh has it, else b->a, else kNone.
  HalfEdgeId find(const Mesh& mesh, VertexId a, VertexId b) const {
    const VertexId u = std::min(a, b), v = std::max(a, b);
    const HalfEdgeId t = find_up(mesh, u, v);
    if (t == kNone) return find_lonely(u, v);
    if (a < b || mesh.twin(t) == kNone) return t;
    return mesh.twin(t);
  }
};

[[noreturn]] void non_manifold(VertexId a, VertexId b) {
  throw RuntimeError(fmt::format("mesh: edge {}-{} is non-manifold (used twice in one direction)", std::min(a, b),
                                 std::max(a, b)));
}

// The same twins as Mesh::build_twins (an edge's two half-edges, opposite ways), in
// O(n) instead of an O(n log n) sort over all half-edges: on a million-post tile the
// sort cost as much as the whole raster triangulation. Twins are unique when no edge
// is used twice in one direction; that is checked (RuntimeError otherwise).
void assign_twins(Mesh& mesh, EdgeIndex& index) {
  auto& twin = mesh.twin_array();
  const std::size_t vertices = index.start.size() - 1;
  for (VertexId u = 0; u < vertices; ++u)
    for (std::uint32_t k = index.start[u]; k < index.start[u + 1]; ++k)
      for (std::uint32_t j = k + 1; j < index.start[u + 1]; ++j)
        if (mesh.dest(index.order[j]) == mesh.dest(index.order[k])) non_manifold(u, mesh.dest(index.order[k]));
  const std::size_t nh = mesh.num_half_edges();
  for (HalfEdgeId h = 0; h < nh; ++h) {
    const VertexId a = mesh.origin(h), b = mesh.dest(h);
    if (a < b) continue;
    const HalfEdgeId t = index.find_up(mesh, b, a);
    if (t == kNone) {
      index.lonely.push_back({(static_cast<std::uint64_t>(b) << 32) | a, h});
      continue;
    }
    if (twin[t] != kNone) non_manifold(a, b);
    twin[h] = t;
    twin[t] = h;
  }
  std::sort(index.lonely.begin(), index.lonely.end());
  for (std::size_t i = 1; i < index.lonely.size(); ++i)
    if (index.lonely[i].key == index.lonely[i - 1].key)
      non_manifold(static_cast<VertexId>(index.lonely[i].key >> 32),
                   static_cast<VertexId>(index.lonely[i].key & 0xFFFFFFFFu));
}

}  // namespace

TNModel to_model(WorkPoints&& points, CdtResult&& cdt, Topology&& topo, const std::string& crs_wkt,
                 ConstructionReport&& report, const TerrainSamples* raster) {
  TNModel model;
  model.crs_wkt = crs_wkt;
  // Final ids: the kept points in pre-id order, compacted in place and handed over.
  const std::size_t n = points.xyz.size();
  std::vector<VertexId> final_of;
  final_of.reserve(n);
  final_of.assign(n, kNone);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (points.flags[i] != 0) {
      final_of[i] = static_cast<VertexId>(count);
      points.xyz[count] = points.xyz[i];
      points.flags[count] = points.flags[i];
      ++count;
    }
  points.xyz.resize(count);
  points.flags.resize(count);
  model.points.assign(std::move(points.xyz), std::move(points.flags));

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
  std::vector<std::uint32_t> start;
  start.reserve(count + 1);
  start.assign(count + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) ++start[canonical(t)[0]];
  for (std::size_t i = 1; i < count; ++i) start[i] += start[i - 1];
  Level level;
  Mesh& mesh = level.mesh;
  auto& origin = mesh.origin_array();
  origin.reserve(3 * nt);
  origin.resize(3 * nt);
  // Filled backwards from each bucket's end, so a bucket holds its triangles in input
  // order without a second offset array.
  for (std::size_t t = nt; t-- > 0;) {
    const auto v = canonical(t);
    std::copy(v.begin(), v.end(), origin.begin() + 3 * --start[v[0]]);
  }
  start[count] = static_cast<std::uint32_t>(nt);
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
  std::vector<std::array<std::uint32_t, 3>>().swap(cdt.triangles);

  // Networks in final ids.
  for (std::size_t nw = 0; nw < topo.networks.size(); ++nw) {
    for (Node& node : topo.networks[nw].nodes) node.vertex = final_of[node.vertex];
    for (VertexId& v : topo.chains[nw].vertices) v = final_of[v];
  }
  for (Bridge& b : topo.bridges) b.vertex = final_of[b.vertex];
  if (raster && raster->grid_cols > 0 && raster->grid_rows > 0 &&
      raster->post_index.size() == static_cast<std::size_t>(raster->grid_cols) * raster->grid_rows) {
    LatticeVertices& lattice = model.lattice;
    lattice.cols = raster->grid_cols;
    lattice.rows = raster->grid_rows;
    lattice.vertex.resize(raster->post_index.size());
    for (std::size_t p = 0; p < raster->post_index.size(); ++p) {
      const std::uint32_t i = raster->post_index[p];
      lattice.vertex[p] = i < points.first_network ? final_of[i] : kNone;
    }
  }
  std::vector<VertexId>().swap(final_of);

  auto& twin = mesh.twin_array();
  twin.reserve(3 * nt);
  twin.assign(3 * nt, kNone);
  auto& flags = mesh.flag_array();
  flags.reserve(3 * nt);
  flags.assign(3 * nt, 0);
  EdgeIndex index(mesh, count, std::move(start));
  assign_twins(mesh, index);

  // Link edges flagged on both half-edges.
  level.chains.resize(topo.networks.size());
  for (std::size_t nw = 0; nw < topo.networks.size(); ++nw) {
    const CurveNetwork& cn = topo.networks[nw];
    LinkChains& lc = topo.chains[nw];
    const std::uint8_t flag = kEdgeConstrained | edge_flag(cn.cls);
    for (LinkId l = 0; l < lc.num_links(); ++l) {
      const auto c = lc.chain(l);
      for (std::size_t i = 0; i + 1 < c.size(); ++i) {
        const HalfEdgeId h = index.find(mesh, c[i], c[i + 1]);
        if (h == kNone)
          throw RuntimeError(fmt::format("construct: network {} link {}: edge {}-{} is not in the mesh", cn.name, l,
                                         c[i], c[i + 1]));
        mesh.add_flags(h, flag);
        if (mesh.twin(h) != kNone) mesh.add_flags(mesh.twin(h), flag);
      }
    }
    level.chains[nw] = std::move(lc);
  }
  level.tolerance = 0;
  model.networks = std::move(topo.networks);
  model.bridges = std::move(topo.bridges);
  model.levels.push_back(std::move(level));
  model.report = std::move(report);
  return model;
}

}  // namespace tnm
