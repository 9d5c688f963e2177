#include "export/export_tiles.hpp"

#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {

ExportTiles tiles_from_files(std::vector<std::filesystem::path> files) {
  ExportTiles t;
  for (const auto& f : files) t.names.push_back(f.stem().string());
  t.visit = [files = std::move(files)](std::size_t i, const std::function<void(const TNModel&)>& fn) {
    const TNModel model = read_tile(files.at(i));
    fn(model);
  };
  return t;
}

ExportTiles tiles_from_models(std::vector<const TNModel*> models, std::vector<std::string> names) {
  if (names.empty())
    for (std::size_t i = 0; i < models.size(); ++i) names.push_back(std::to_string(i));
  if (names.size() != models.size())
    throw RuntimeError("export: " + std::to_string(names.size()) + " tile names for " +
                       std::to_string(models.size()) + " tiles");
  for (std::size_t i = 0; i < models.size(); ++i)
    if (!models[i]) throw RuntimeError("export: tile " + names[i] + " has no model (null pointer)");
  ExportTiles t;
  t.names = std::move(names);
  t.visit = [models = std::move(models)](std::size_t i, const std::function<void(const TNModel&)>& fn) {
    fn(*models.at(i));
  };
  return t;
}

}  // namespace tnm
