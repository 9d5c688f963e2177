#include "pipeline/run_job.hpp"

#include <fstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "config/config_to_yaml.hpp"
#include "construct/build_finest_level.hpp"
#include "core/checksum.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "decimate/build_levels.hpp"
#include "export/exporters.hpp"
#include "export/store_export.hpp"
#include "geo/utm.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "model/checks.hpp"
#include "partition/tile_key.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;

std::string working_crs(const JobConfig& cfg, std::vector<std::string>* warnings) {
  if (cfg.crs != "auto") return resolve_crs(cfg.crs, "crs");
  if (cfg.terrain.empty()) throw ConfigError(cfg.file.string() + ": terrain: no terrain input");
  const fs::path base = cfg.file.parent_path();
  Box2 lonlat;
  std::string first_wkt;
  for (const auto& t : cfg.terrain) {
    const TerrainInfo info = inspect_terrain(t, base);
    if (first_wkt.empty()) first_wkt = info.crs_wkt;
    if (!is_geographic(info.crs_wkt)) return info.crs_wkt;  // projected or local: keep it
    lonlat.expand(info.lonlat);
  }
  const UtmChoice choice = choose_utm_ups(lonlat);
  if (!choice.warning.empty() && warnings) warnings->push_back(choice.warning);
  return resolve_crs("EPSG:" + std::to_string(choice.epsg), "crs");
}

namespace {

TerrainSamples read_all_terrain(const JobConfig& cfg, const std::string& wkt) {
  const fs::path base = cfg.file.parent_path();
  TerrainSamples all;
  for (std::size_t i = 0; i < cfg.terrain.size(); ++i) {
    TerrainSamples s = read_terrain(cfg.terrain[i], base, wkt, cfg.rules.on_bad_sample);
    if (i == 0) {
      all = std::move(s);
      continue;
    }
    // Several terrain inputs: concatenate; the grid structure only holds for one raster.
    all.grid_cols = all.grid_rows = 0;
    all.post_index.clear();
    all.points.insert(all.points.end(), s.points.begin(), s.points.end());
    all.nodata_skipped += s.nodata_skipped;
    all.invalid_skipped += s.invalid_skipped;
    all.duplicates_skipped += s.duplicates_skipped;
    if (s.domain.size() > all.domain.size()) all.domain = s.domain;
  }
  return all;
}

// The job's configuration fingerprint: a hash of the effective config (defaults filled
// in), so cosmetic edits of the YAML file do not change it.
std::string config_hash(const JobConfig& cfg) {
  Hash64 h;
  h.add(config_to_yaml(cfg));
  return h.hex();
}

std::string export_extension(const std::string& format) {
  return store_export_extension(format);
}

}  // namespace

std::vector<std::string> validate_job(const JobConfig& cfg) {
  std::vector<std::string> warnings;
  const std::string wkt = working_crs(cfg, &warnings);
  const fs::path base = cfg.file.parent_path();
  std::vector<Vec2> domain;
  for (const auto& t : cfg.terrain) inspect_terrain(t, base);
  // Networks are read in full (clipping needs a domain): use the first terrain's.
  const TerrainSamples terrain = read_all_terrain(cfg, wkt);
  for (const auto& n : cfg.networks)
    read_network(n, base, wkt, terrain.domain, cfg.rules.on_bad_feature, &warnings);
  return warnings;
}

RunSummary run_job(const JobConfig& cfg, const RunOptions& opt) {
  RunSummary sum;
  sum.store = cfg.job.output;
  auto stage = [&](const std::string& name, Timer& t) {
    sum.stages.push_back({name, t.seconds(), peak_rss_bytes()});
    spdlog::info("[tile 0_0] {} done in {:.2f} s", name, t.seconds());
    t.reset();
  };
  Timer t;
  const std::string wkt = working_crs(cfg, &sum.warnings);
  sum.crs_name = crs_name(wkt);
  for (const auto& w : sum.warnings) spdlog::warn("{}", w);
  spdlog::info("working CRS: {}", sum.crs_name);

  const fs::path base = cfg.file.parent_path();
  TerrainSamples terrain = read_all_terrain(cfg, wkt);
  sum.samples = terrain.points.size();
  sum.cells = terrain.grid_cols > 0 ? static_cast<std::size_t>(terrain.grid_cols) * terrain.grid_rows
                                    : terrain.points.size();
  std::vector<NetworkData> networks;
  for (const auto& n : cfg.networks) {
    std::vector<std::string> w;
    networks.push_back({n, read_network(n, base, wkt, terrain.domain, cfg.rules.on_bad_feature, &w)});
    for (auto& s : w) spdlog::warn("{}", s);
    sum.warnings.insert(sum.warnings.end(), w.begin(), w.end());
  }
  stage("read", t);
  if (opt.dry_run) return sum;

  TNModel model = build_finest_level(terrain, networks, cfg.rules, wkt);
  terrain.points.clear();
  terrain.points.shrink_to_fit();
  stage("construct", t);
  for (const auto& w : model.report.warnings) sum.warnings.push_back(w);

  // Every point of T_N is a sample of the certificate; keep them for the measurement.
  const std::vector<Vec3> samples(model.points.points().begin(), model.points.points().end());
  const auto level_stats = build_levels(model, cfg.levels);
  stage("decimate", t);

  Manifest man;
  man.tnm_version = "0.1.0";
  man.job_name = cfg.job.name;
  man.crs_wkt = wkt;
  man.crs_name = sum.crs_name;
  man.config_hash = config_hash(cfg);
  for (const auto& n : model.networks) man.networks.push_back(n.name);
  for (std::size_t k = 0; k < model.levels.size(); ++k) {
    const Level& lv = model.levels[k];
    const VerticalError err = measure_vertical_error(lv.mesh, model.points, samples);
    if (err.max > lv.tolerance + 1e-6)
      throw RuntimeError(fmt::format("level {}: measured max error {:.6f} m exceeds the certified {:.6f} m "
                                     "(internal error: the certificate does not hold)", k, err.max, lv.tolerance));
    ManifestLevel ml;
    ml.level = static_cast<int>(k);
    ml.tolerance = lv.tolerance;
    ml.horizontal = lv.horizontal;
    ml.triangles = lv.mesh.num_triangles();
    ml.vertices = k < model.points.level_sizes().size() ? model.points.level_sizes()[k] : model.points.size();
    for (const auto& c : lv.chains) ml.link_vertices += c.vertices.size();
    ml.max_error = err.max;
    ml.rmse = err.rmse;
    man.levels.push_back(ml);
    sum.levels.push_back({ml.level, ml.tolerance, ml.max_error, ml.rmse, ml.vertices, ml.triangles,
                          ml.link_vertices});
  }
  stage("measure", t);

  for (const auto& n : model.networks) {
    sum.nodes += n.nodes.size();
    sum.links += n.links.size();
  }
  sum.bridges = model.bridges.size();
  const auto& rep = model.report;
  man.summary = {{"samples", sum.samples},
                 {"cells", sum.cells},
                 {"nodes", sum.nodes},
                 {"links", sum.links},
                 {"bridges", sum.bridges},
                 {"samples_nodata", rep.samples_nodata},
                 {"samples_snapped", rep.samples_snapped},
                 {"samples_lake_set", rep.samples_lake_set},
                 {"samples_lake_dropped", rep.samples_lake_dropped},
                 {"river_violations", rep.river_violations},
                 {"river_fixed", rep.river_fixed},
                 {"river_max_change", rep.river_max_change},
                 {"warnings", sum.warnings}};

  fs::create_directories(cfg.job.output / "tiles");
  const TileKey key{0, 0};
  const fs::path tile_rel = fs::path("tiles") / (key.name() + ".tnt");
  const std::string bytes = encode_tile(model);
  write_file_atomic(cfg.job.output / tile_rel, bytes);
  man.tiles.push_back({key.col, key.row, tile_rel.string(), crc32(bytes.data(), bytes.size()),
                       bytes.size(), man.config_hash});
  // The effective configuration (every default filled in), beside the output.
  write_file_atomic(cfg.job.output / "config.yaml", config_to_yaml(cfg));
  write_manifest(cfg.job.output, man);
  stage("write", t);

  for (const auto& out : cfg.outputs) {
    ExportOptions eo;
    eo.level = static_cast<std::size_t>(out.level.value_or(0));
    fs::path path = out.path.empty() ? cfg.job.output / "exports" /
                                           fmt::format("level{}.{}", eo.level, export_extension(out.format))
                                     : out.path;
    if (out.format == "tiles3d" && out.path.empty()) path = cfg.job.output / "exports" / "tiles3d";
    fs::create_directories(path.parent_path());
    if (out.format == "ply") export_ply(model, eo, path);
    else if (out.format == "obj") export_obj(model, eo, path);
    else if (out.format == "gpkg") export_gpkg(model, eo, path);
    else if (out.format == "glb") export_glb(model, eo, path);
    else if (out.format == "tiles3d") export_tiles3d(tiles_from_models({&model}, {"0_0"}), eo, {}, path);
    else if (out.format == "landxml" || out.format == "geojson" || out.format == "geotiff") {
      if (!export_store_output(cfg.job.output, out.format, eo.level, path)) continue;
    } else {
      spdlog::warn("outputs: format '{}' is not implemented yet; skipped", out.format);
      continue;
    }
    sum.exports.push_back(path);
  }
  stage("export", t);
  return sum;
}

}  // namespace tnm
