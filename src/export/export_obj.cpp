// export_obj and write_obj: Wavefront OBJ text.
#include <cstdio>

#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export/merge_level.hpp"
#include "export/network_selection.hpp"
#include "export/output_file.hpp"

namespace tnm {

void write_obj(const LevelSurface& s, const std::filesystem::path& out) {
  OutputFile f(out);
  f.write("# tnm level " + std::to_string(s.level) + ": " + std::to_string(s.vertices.size()) +
          " vertices, " + std::to_string(s.triangles.size()) + " triangles\n");
  char line[128];
  for (const Vec3& v : s.vertices) {
    // %.17g: enough digits that every double reads back to the same value.
    const int n = std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", v.x, v.y, v.z);
    f.write(line, static_cast<std::size_t>(n));
  }
  for (const auto& t : s.triangles) {
    const int n = std::snprintf(line, sizeof line, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
    f.write(line, static_cast<std::size_t>(n));
  }
  f.commit();
}

void export_obj(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out) {
  select_networks(model, opt.networks);  // validates the names; OBJ holds the terrain only
  write_obj(level_surface(model, opt.level), out);
}

void export_obj(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out) {
  write_obj(merge_level(tiles, opt), out);
}

void export_obj(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                const std::filesystem::path& out) {
  export_obj(tiles_from_files(tile_files, opt.level), opt, out);
}

void export_obj(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                const std::filesystem::path& out) {
  export_obj(tiles_from_models(tiles), opt, out);
}

}  // namespace tnm
