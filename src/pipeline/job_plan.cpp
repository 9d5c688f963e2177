#include "pipeline/job_plan.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "pipeline/run_job.hpp"

namespace tnm {
namespace fs = std::filesystem;

JobPlan make_plan(const JobConfig& cfg, int threads) {
  JobPlan plan;
  plan.threads = std::max(1, threads);
  plan.wkt = working_crs(cfg, &plan.warnings);
  plan.crs_name = crs_name(plan.wkt);
  const fs::path base = cfg.file.parent_path();
  std::optional<PostLattice> lattice;
  for (std::size_t i = 0; i < cfg.terrain.size(); ++i) {
    const TerrainInput& t = cfg.terrain[i];
    plan.domain.expand(terrain_extent(t, base, plan.wkt));
    const TerrainInfo info = inspect_terrain(t, base);
    if (!info.height_note.empty()) plan.warnings.push_back(info.height_note);
    plan.total_samples += info.count;
    if (i == 0) {
      if (const auto lat = raster_lattice(info, plan.wkt); lat && cfg.terrain.size() == 1)
        lattice = PostLattice{lat->x_first, lat->y_first, lat->dx, lat->dy, lat->cols, lat->rows};
    }
  }
  if (plan.domain.empty()) throw InputError("terrain: the inputs have no extent");
  plan.outline = terrain_domain(cfg.terrain, base, plan.wkt, &plan.warnings);
  plan.lattice = lattice.has_value();
  const double area = std::max(plan.domain.width() * plan.domain.height(), 1e-9);
  plan.post_spacing = lattice ? std::max(lattice->dx, lattice->dy)
                              : std::sqrt(area / std::max<double>(1.0, static_cast<double>(plan.total_samples)));
  try {
    plan.scheme = make_tiling(plan.domain, cfg.tiling.tile_size, lattice);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", cfg.file.string(), e.what()));
  }
  plan.borders = all_borders(plan.scheme);
  std::uint64_t largest = 0;
  for (const TileKey& k : plan.scheme.tiles()) {
    TilePlan tp;
    tp.key = k;
    tp.box = plan.scheme.tile_box(k);
    const double share = (tp.box.width() * tp.box.height()) / area;
    tp.samples = static_cast<std::uint64_t>(std::ceil(share * plan.total_samples));
    tp.memory = tp.samples * kBytesPerSample;
    largest = std::max(largest, tp.memory);
    plan.tiles.push_back(tp);
  }
  plan.memory_peak = kBaseBytes + static_cast<std::uint64_t>(plan.threads + 1) * largest;
  if (cfg.job.memory_limit > 0 && largest + kBaseBytes > cfg.job.memory_limit)
    throw ConfigError(fmt::format(
        "{}: job.memory_limit: a tile needs about {:.0f} MiB but the limit is {:.0f} MiB "
        "(expected a smaller tiling.tile_size or a larger memory_limit)",
        cfg.file.string(), (largest + kBaseBytes) / 1048576.0, cfg.job.memory_limit / 1048576.0));
  return plan;
}

nlohmann::json plan_to_json(const JobPlan& plan) {
  nlohmann::json j;
  j["crs"] = plan.crs_name;
  j["domain"] = {plan.domain.min_x, plan.domain.min_y, plan.domain.max_x, plan.domain.max_y};
  j["lattice"] = plan.lattice;
  const auto& s = plan.scheme;
  j["tiling"] = {{"x0", s.x0}, {"y0", s.y0}, {"size_x", s.size_x}, {"size_y", s.size_y},
                 {"x_end", s.x_end}, {"y_end", s.y_end}, {"cols", s.cols}, {"rows", s.rows}};
  j["tiles"] = nlohmann::json::array();
  for (const auto& t : plan.tiles)
    j["tiles"].push_back({{"tile", t.key.name()},
                          {"box", {t.box.min_x, t.box.min_y, t.box.max_x, t.box.max_y}},
                          {"samples", t.samples},
                          {"memory", t.memory}});
  j["borders"] = nlohmann::json::array();
  for (const auto& b : plan.borders) j["borders"].push_back(b.name());
  j["samples"] = plan.total_samples;
  j["threads"] = plan.threads;
  j["memory_peak"] = plan.memory_peak;
  j["warnings"] = plan.warnings;
  return j;
}

std::string plan_table(const JobPlan& plan) {
  const auto& s = plan.scheme;
  std::string out = fmt::format(
      "working CRS  {}\ndomain       {:.1f} {:.1f} .. {:.1f} {:.1f}\ntiles        {} x {} = {} of {:.1f} x {:.1f}{}\n"
      "borders      {}\nsamples      {}\nmemory       {:.0f} MiB peak with {} thread(s) ({} tiles in flight)\n",
      plan.crs_name, plan.domain.min_x, plan.domain.min_y, plan.domain.max_x, plan.domain.max_y, s.cols, s.rows,
      s.num_tiles(), s.size_x, s.size_y, plan.lattice ? " (snapped to raster posts)" : "", plan.borders.size(),
      plan.total_samples, plan.memory_peak / 1048576.0, plan.threads, plan.threads + 1);
  out += fmt::format("{:>8} {:>14} {:>14} {:>14} {:>14} {:>10} {:>10}\n", "tile", "min x", "min y", "max x", "max y",
                     "samples", "MiB");
  const std::size_t shown = std::min<std::size_t>(plan.tiles.size(), 40);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto& t = plan.tiles[i];
    out += fmt::format("{:>8} {:>14.1f} {:>14.1f} {:>14.1f} {:>14.1f} {:>10} {:>10.1f}\n", t.key.name(), t.box.min_x,
                       t.box.min_y, t.box.max_x, t.box.max_y, t.samples, t.memory / 1048576.0);
  }
  if (shown < plan.tiles.size()) out += fmt::format("... and {} more tiles\n", plan.tiles.size() - shown);
  return out;
}

}  // namespace tnm
