#include "qa/lake_regions.hpp"

namespace tnm {

LakeRegions find_lake_regions(const TNModel& m, std::size_t level) {
  LakeRegions out;
  const Level& lv = m.levels.at(level);
  const Mesh& mesh = lv.mesh;
  const auto& P = m.points;
  out.on_lake_link.assign(P.size(), 0);
  bool any_lake = false;
  for (std::size_t n = 0; n < m.networks.size() && n < lv.chains.size(); ++n)
    if (m.networks[n].cls == NetworkClass::lake)
      for (const VertexId v : lv.chains[n].vertices) out.on_lake_link[v] = any_lake = 1;
  const std::size_t nt = mesh.num_triangles();
  out.region.assign(nt, kNone);
  if (!any_lake) return out;
  auto lake_vertex = [&](VertexId v) { return (P.flags(v) & kPointLake) != 0 || out.on_lake_link[v]; };
  auto neutral = [&](VertexId v) {
    return (P.flags(v) & (kPointBorder | kPointNetwork)) != 0 && !lake_vertex(v);
  };
  std::vector<std::uint8_t> seen(nt, 0);
  std::vector<TriangleId> stack, tris;
  for (TriangleId seed = 0; seed < nt; ++seed) {
    if (seen[seed]) continue;
    tris.clear();
    stack.assign(1, seed);
    seen[seed] = 1;
    bool lake = true, has_lake_vertex = false;
    while (!stack.empty()) {
      const TriangleId t = stack.back();
      stack.pop_back();
      tris.push_back(t);
      for (int i = 0; i < 3; ++i) {
        const VertexId v = mesh.vertex(t, i);
        if (lake_vertex(v))
          has_lake_vertex = true;
        else if (!neutral(v))
          lake = false;
        const HalfEdgeId h = 3 * t + i;
        if (mesh.flags(h) & kEdgeLake) continue;
        const HalfEdgeId tw = mesh.twin(h);
        if (tw == kNone || seen[Mesh::triangle(tw)]) continue;
        seen[Mesh::triangle(tw)] = 1;
        stack.push_back(Mesh::triangle(tw));
      }
    }
    if (!lake || !has_lake_vertex) continue;
    for (const TriangleId t : tris) out.region[t] = out.count;
    ++out.count;
  }
  return out;
}

}  // namespace tnm
