// export_glb: one level as a single glb, the tiles merged watertight by the streaming
// SurfaceWelder (export/merge_level.hpp) and their network lines gathered per network.
#include <algorithm>

#include "core/error.hpp"
#include "export/exporters.hpp"
#include "export/merge_level.hpp"
#include "export/network_lines.hpp"
#include "export/network_selection.hpp"
#include "export/write_glb.hpp"
#include "io/crs.hpp"

namespace tnm {

void export_glb(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out,
                GltfFrame::Kind frame) {
  if (tiles.size() == 0) throw ConfigError("export: no tiles to merge");
  SurfaceWelder welder(opt.level);
  std::vector<NetworkLines> lines;
  std::string crs_wkt;
  double tolerance = 0;
  tiles.for_each([&](std::size_t i, const TNModel& m) {
    const auto selected = select_networks(m, opt.networks);
    welder.add(m, tiles.names[i]);  // checks the level and the CRS
    auto tile_lines = network_lines(m, opt.level, selected);
    if (i == 0) {
      crs_wkt = m.crs_wkt;
      tolerance = m.levels[opt.level].tolerance;
      lines = std::move(tile_lines);
      return;
    }
    for (const NetworkLines& t : tile_lines) {
      auto it =
          std::find_if(lines.begin(), lines.end(), [&](const NetworkLines& l) { return l.name == t.name; });
      if (it == lines.end())
        throw RuntimeError("export: tile " + tiles.names[i] + " has network " + t.name + " but tile " +
                           tiles.names[0] + " has not");
      append_lines(*it, t);
    }
  });
  const std::string what = out.string();
  const GltfFrame f = frame == GltfFrame::Kind::ecef
                          ? GltfFrame::ecef(crs_wkt, what,
                                            opt.ellipsoidal_heights ? GltfFrame::Heights::ellipsoidal
                                                                    : GltfFrame::Heights::orthometric)
                          : GltfFrame::local();
  GlbMeta meta;
  meta.tolerance = tolerance;
  if (!crs_wkt.empty()) {
    try {
      meta.crs_name = crs_name(crs_wkt);
    } catch (const Error&) {
      meta.crs_name = "unknown";  // only a label in asset.extras
    }
  }
  write_glb(glb_content(welder.take(), std::move(lines), f, what), meta, out);
}

void export_glb(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out,
                GltfFrame::Kind frame) {
  export_glb(tiles_from_models({&model}), opt, out, frame);
}

void export_glb(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                const std::filesystem::path& out, GltfFrame::Kind frame) {
  export_glb(tiles_from_files(tile_files, opt.level), opt, out, frame);
}

void export_glb(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                const std::filesystem::path& out, GltfFrame::Kind frame) {
  export_glb(tiles_from_models(tiles), opt, out, frame);
}

}  // namespace tnm
