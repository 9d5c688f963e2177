#include "export/level_surface.hpp"

#include "core/error.hpp"

namespace tnm {

void check_export_level(const TNModel& model, std::size_t level) {
  if (level >= model.levels.size())
    throw ConfigError(
        "export: level " + std::to_string(level) + " does not exist (the model has " +
        std::to_string(model.levels.size()) + " levels" +
        (model.levels.empty() ? std::string() : ", 0.." + std::to_string(model.levels.size() - 1)) + ")");
}

LevelSurface level_surface(const TNModel& model, std::size_t level) {
  check_export_level(model, level);
  const Mesh& mesh = model.levels[level].mesh;
  LevelSurface s;
  s.level = static_cast<int>(level);
  // One pass marks the used vertices, one numbers them in point order: O(V + H), and
  // the numbering does not depend on the triangle order.
  std::vector<std::uint32_t> new_id(model.points.size(), kNone);
  for (VertexId v : mesh.origins()) {
    if (v >= new_id.size())
      throw RuntimeError("export: level " + std::to_string(level) + " uses vertex " + std::to_string(v) +
                         " but the model has " + std::to_string(model.points.size()) + " points");
    new_id[v] = 0;
  }
  for (VertexId v = 0; v < new_id.size(); ++v)
    if (new_id[v] == 0) {
      new_id[v] = static_cast<std::uint32_t>(s.vertices.size());
      s.vertices.push_back(model.points[v]);
    }
  s.triangles.reserve(mesh.num_triangles());
  for (TriangleId t = 0; t < mesh.num_triangles(); ++t)
    s.triangles.push_back({new_id[mesh.vertex(t, 0)], new_id[mesh.vertex(t, 1)], new_id[mesh.vertex(t, 2)]});
  return s;
}

}  // namespace tnm
