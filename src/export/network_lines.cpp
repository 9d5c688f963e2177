#include "export/network_lines.hpp"

#include "core/error.hpp"
#include "export/level_surface.hpp"

namespace tnm {

std::size_t NetworkLines::num_segments() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 1 < offsets.size(); ++i)
    if (offsets[i + 1] > offsets[i]) n += offsets[i + 1] - offsets[i] - 1;
  return n;
}

void NetworkLines::add_polyline(std::span<const Vec3> polyline) {
  if (points.size() + polyline.size() >= kNone)
    throw RuntimeError("export: network " + name + " has more than 2^32 - 2 line points");
  points.insert(points.end(), polyline.begin(), polyline.end());
  offsets.push_back(static_cast<std::uint32_t>(points.size()));
}

std::vector<NetworkLines> network_lines(const TNModel& model, std::size_t level,
                                        const std::vector<std::size_t>& selected) {
  check_export_level(model, level);
  const Level& lev = model.levels[level];
  std::vector<NetworkLines> out;
  std::vector<Vec3> poly;
  for (std::size_t n : selected) {
    if (n >= model.networks.size() || n >= lev.chains.size())
      throw RuntimeError("export: level " + std::to_string(level) + " has no link chains for network " +
                         std::to_string(n));
    NetworkLines lines;
    lines.name = model.networks[n].name;
    lines.cls = model.networks[n].cls;
    const LinkChains& chains = lev.chains[n];
    lines.points.reserve(chains.vertices.size());
    for (LinkId l = 0; l < chains.num_links(); ++l) {
      poly.clear();
      for (VertexId v : chains.chain(l)) {
        if (v >= model.points.size())
          throw RuntimeError("export: network " + lines.name + " link " + std::to_string(l) +
                             " uses vertex " + std::to_string(v) + " but the model has " +
                             std::to_string(model.points.size()) + " points");
        poly.push_back(model.points[v]);
      }
      lines.add_polyline(poly);
    }
    out.push_back(std::move(lines));
  }
  return out;
}

void append_lines(NetworkLines& into, const NetworkLines& more) {
  for (std::size_t i = 0; i < more.num_polylines(); ++i)
    into.add_polyline(std::span<const Vec3>(more.points.data() + more.offsets[i],
                                            more.points.data() + more.offsets[i + 1]));
}

}  // namespace tnm
