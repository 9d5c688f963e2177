#include "pipeline/run_job.hpp"

#include <algorithm>
#include <thread>

#include <fmt/format.h>

#include "core/error.hpp"
#include "geo/utm.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "pipeline/feature_checks.hpp"
#include "pipeline/job_plan.hpp"
#include "pipeline/tiled_job.hpp"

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
  }
  return all;
}

}  // namespace

std::vector<std::string> validate_job(const JobConfig& cfg) {
  std::vector<std::string> warnings;
  const std::string wkt = working_crs(cfg, &warnings);
  const fs::path base = cfg.file.parent_path();
  for (const auto& t : cfg.terrain)
    if (const TerrainInfo info = inspect_terrain(t, base); !info.height_note.empty())
      warnings.push_back(info.height_note);
  const TerrainSamples terrain = read_all_terrain(cfg, wkt);
  // Networks are clipped to the domain `tnm run` uses (the plan's).
  const std::vector<Vec2> domain = terrain_domain(cfg.terrain, base, wkt, &warnings);
  const RulesSection& r = cfg.rules;
  std::uint64_t outliers = 0;
  for (const Vec3& p : terrain.points)
    if (r.outliers && !(p.z >= r.outlier_min_z && p.z <= r.outlier_max_z)) {
      if (r.on_bad_sample == "fail")
        throw InputError(fmt::format("terrain: height {} at ({}, {}) is outside rules.outliers [{}, {}] "
                                     "(on_bad_sample: fail)",
                                     p.z, p.x, p.y, r.outlier_min_z, r.outlier_max_z));
      ++outliers;
    }
  if (outliers)
    warnings.push_back(fmt::format("terrain: {} sample(s) outside rules.outliers [{}, {}] will be skipped", outliers,
                                   r.outlier_min_z, r.outlier_max_z));
  for (const auto& n : cfg.networks) {
    NetworkData net{n, read_network(n, base, wkt, domain, cfg.rules.on_bad_feature, &warnings)};
    check_network_features(net, cfg.rules, &warnings);
  }
  return warnings;
}

RunSummary run_job(const JobConfig& cfg, const RunOptions& opt) {
  int threads = opt.threads >= 0 ? opt.threads : cfg.job.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const JobPlan plan = make_plan(cfg, threads);
  if (opt.dry_run) {
    RunSummary sum;
    sum.store = cfg.job.output;
    sum.crs_name = plan.crs_name;
    sum.warnings = plan.warnings;
    sum.cells = plan.total_samples;
    return sum;
  }
  TiledOptions topt;
  topt.threads = threads;
  topt.resume = opt.resume;
  return run_tiled_job(cfg, plan, topt);
}

}  // namespace tnm
