#include "model/tn_model.hpp"

namespace tnm {

void TNModel::permute_vertices(std::span<const VertexId> new_of_old) {
  points.permute(new_of_old);
  for (auto& level : levels) {
    level.mesh.remap_vertices(new_of_old);
    for (auto& c : level.chains)
      for (auto& v : c.vertices) v = new_of_old[v];
  }
  for (auto& net : networks)
    for (auto& n : net.nodes)
      if (n.vertex != kNone) n.vertex = new_of_old[n.vertex];
  for (auto& b : bridges)
    if (b.vertex != kNone) b.vertex = new_of_old[b.vertex];
  for (auto& v : lattice.vertex)
    if (v != kNone) v = new_of_old[v];
}

}  // namespace tnm
