#include "export/export_tiles.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <exception>
#include <memory>

#include "core/error.hpp"
#include "store/tile_file.hpp"

namespace tnm {

ExportTiles tiles_from_files(std::vector<std::filesystem::path> files, std::optional<std::size_t> level) {
  ExportTiles t;
  for (const auto& f : files) t.names.push_back(f.stem().string());
  auto shared = std::make_shared<const std::vector<std::filesystem::path>>(std::move(files));
  t.load = [shared, level](std::size_t i) { return read_tile(shared->at(i), level); };
  t.visit = [load = t.load](std::size_t i, const std::function<void(const TNModel&)>& fn) { fn(load(i)); };
  return t;
}

void ExportTiles::for_each(const std::function<void(std::size_t, const TNModel&)>& fn) const {
  const std::size_t n = size();
  const auto threads = static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
  if (!load || threads < 2 || n < 2) {
    for (std::size_t i = 0; i < n; ++i) visit(i, [&](const TNModel& m) { fn(i, m); });
    return;
  }
  // Read ahead: one tile being read per thread, handed over in order.
  struct Item {
    std::size_t i = 0;
    std::unique_ptr<TNModel> model;
    std::exception_ptr error;
  };
  std::size_t next = 0;
  tbb::parallel_pipeline(
      threads, tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                                   [&](tbb::flow_control& fc) -> std::size_t {
                                                     if (next == n) fc.stop();
                                                     return next++;
                                                   }) &
                   tbb::make_filter<std::size_t, std::shared_ptr<Item>>(
                       tbb::filter_mode::parallel,
                       [&](std::size_t i) {
                         auto item = std::make_shared<Item>();
                         item->i = i;
                         try {
                           item->model = std::make_unique<TNModel>(load(i));
                         } catch (...) {
                           item->error = std::current_exception();
                         }
                         return item;
                       }) &
                   tbb::make_filter<std::shared_ptr<Item>, void>(tbb::filter_mode::serial_in_order,
                                                                 [&](const std::shared_ptr<Item>& item) {
                                                                   if (item->error)
                                                                     std::rethrow_exception(item->error);
                                                                   fn(item->i, *item->model);
                                                                   item->model.reset();
                                                                 }));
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
