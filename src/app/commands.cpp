#include "app/commands.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "app/cmd_qa.hpp"
#include "app/cmd_render.hpp"
#include "app/export_area.hpp"
#include "app/progress.hpp"
#include "config/load_config.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "export/exporters.hpp"
#include "partition/shard.hpp"
#include "pipeline/job_plan.hpp"
#include "pipeline/run_job.hpp"
#include "pipeline/tiled_job.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

struct Args {
  std::string config;
  int threads = -1;
  bool dry_run = false;
  std::string progress = "auto";
  std::string store;
  bool json = false;
  std::optional<int> level;
  std::optional<double> tolerance;
  std::string format;
  std::string output;
  std::string networks;
  std::string shard = "1/1";
  bool finalize = false;
  bool resume = false;
  bool local = false;
  bool ellipsoidal = false;
  ExportAreaArgs area;  // --aoi, --crs, --resolution, --network-graph (app/export_area.hpp)
};
Args args;

void print_run_summary(const RunSummary& s, double seconds) {
  std::cout << fmt::format("\ntnm run: store written to {}\n",
                           fs::absolute(s.store).lexically_normal().string());
  std::cout << fmt::format("  working CRS   {}\n", s.crs_name);
  std::cout << fmt::format("  samples       {} (cells {})\n", s.samples, s.cells);
  std::cout << fmt::format("  networks      {} nodes, {} links, {} bridges\n", s.nodes, s.links, s.bridges);
  std::cout << fmt::format("  {:>5} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10}\n", "level", "tolerance",
                           "vertices", "triangles", "link verts", "max err", "rmse");
  for (auto it = s.levels.rbegin(); it != s.levels.rend(); ++it)
    std::cout << fmt::format("  {:>5} {:>10.3f} {:>10} {:>10} {:>12} {:>10.3f} {:>10.3f}\n", it->level,
                             it->tolerance, it->vertices, it->triangles, it->link_vertices, it->max_error,
                             it->rmse);
  std::cout << fmt::format("  tiles         {} built, {} unchanged (skipped), {} failed, {} without data\n",
                           s.tiles_built, s.tiles_reused, s.tiles_failed, s.tiles_empty);
  std::cout << fmt::format("  borders       {} built, {} unchanged (skipped)\n", s.borders_built,
                           s.borders_reused);
  if (s.samples_skipped + s.features_skipped > 0)
    std::cout << fmt::format("  bad input     {} samples, {} features skipped (listed in qa/input.json)\n",
                             s.samples_skipped, s.features_skipped);
  std::cout << "  stages       ";
  for (const auto& st : s.stages) std::cout << fmt::format(" {} {:.2f}s", st.stage, st.seconds);
  std::cout << "\n  peak memory  ";  // the process peak at the end of each stage
  for (const auto& st : s.stages) std::cout << fmt::format(" {} {:.0f}MiB", st.stage, st.peak_rss / 1048576.0);
  std::cout << fmt::format("\n  total         {:.2f} s, {:.0f} cells/s, peak memory {:.1f} MiB\n", seconds,
                           seconds > 0 ? s.cells / seconds : 0.0, peak_rss_bytes() / 1048576.0);
  if (s.border_vetoes)
    std::cout << fmt::format("  border vetoes {} removals kept, {} extra tile round(s)\n", s.border_vetoes,
                             s.border_rounds);
  for (const auto& e : s.exports) std::cout << fmt::format("  export        {}\n", e.string());
  if (!s.warnings.empty()) {
    std::cout << fmt::format("  warnings      {} (first: {}; all with --log-level debug)\n",
                             s.warnings.size(), s.warnings.front());
    for (const auto& w : s.warnings) spdlog::debug("warning: {}", w);
  }
}

int resolve_threads(const JobConfig& cfg) {
  int n = args.threads >= 0 ? args.threads : cfg.job.threads;
  if (n <= 0) n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return n;
}

int cmd_run() {
  Timer t;
  const JobConfig cfg = load_config(args.config);
  const ShardSpec shard = parse_shard(args.shard);
  const int threads = resolve_threads(cfg);
  const JobPlan plan = make_plan(cfg, threads);
  if (args.dry_run) {
    std::cout << plan_table(plan) << "tnm run --dry-run: nothing written\n";
    return 0;
  }
  // Every job goes through the tiled driver; a single-tile job is a 1 x 1 tiling.
  TiledOptions topt;
  topt.threads = threads;
  topt.shard = shard;
  topt.finalize_only = args.finalize;
  topt.resume = args.resume;
  ProgressDisplay display(args.progress);
  topt.progress = display.progress();
  const RunSummary s = run_tiled_job(cfg, plan, topt);
  if (shard.count > 1 && !args.finalize) {
    std::cout << fmt::format(
        "tnm run: shard {}/{} done in {:.2f} s ({} tiles built, {} unchanged); "
        "run `tnm run {} --finalize` when all are\n",
        shard.index, shard.count, t.seconds(), s.tiles_built, s.tiles_reused, args.config);
    return 0;
  }
  print_run_summary(s, t.seconds());
  return 0;
}

int cmd_plan() {
  const JobConfig cfg = load_config(args.config);
  const JobPlan plan = make_plan(cfg, resolve_threads(cfg));
  for (const auto& w : plan.warnings) std::cout << "warning: " << w << "\n";
  std::cout << plan_table(plan);
  const std::string json = plan_to_json(plan).dump(2) + "\n";
  if (!args.output.empty()) {
    write_file_atomic(args.output, json);
    std::cout << "plan written to " << args.output << "\n";
  }
  return 0;
}

int cmd_validate() {
  const JobConfig cfg = load_config(args.config);
  const auto warnings = validate_job(cfg);
  for (const auto& w : warnings) std::cout << "warning: " << w << "\n";
  std::cout << fmt::format("{}: valid ({} terrain input(s), {} network(s))\n", args.config,
                           cfg.terrain.size(), cfg.networks.size());
  return 0;
}

int cmd_info() {
  const Manifest m = read_manifest(args.store);
  if (args.json) {
    std::cout << to_json(m).dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("store     {}\njob       {}\nCRS       {}\ntiles     {}\nnetworks  ", args.store,
                           m.job_name, m.crs_name, m.tiles.size());
  for (std::size_t i = 0; i < m.networks.size(); ++i) std::cout << (i ? ", " : "") << m.networks[i];
  std::cout << "\n";
  if (m.summary.is_object())
    for (const char* k : {"samples", "nodes", "links", "bridges"})
      if (m.summary.contains(k)) std::cout << fmt::format("{:<9} {}\n", k, m.summary[k].dump());
  std::cout << fmt::format("{:>5} {:>10} {:>10} {:>10} {:>10} {:>12} {:>10} {:>10}\n", "level", "tolerance",
                           "horizontal", "vertices", "triangles", "link verts", "max err", "rmse");
  for (auto it = m.levels.rbegin(); it != m.levels.rend(); ++it)
    std::cout << fmt::format("{:>5} {:>10.3f} {:>10.3f} {:>10} {:>10} {:>12} {:>10.4f} {:>10.4f}\n",
                             it->level, it->tolerance, it->horizontal, it->vertices, it->triangles,
                             it->link_vertices, it->max_error, it->rmse);
  return 0;
}

int cmd_export_tiles3d(const Manifest& m) {
  if (args.level || args.tolerance)
    throw ConfigError("--format tiles3d writes every level: drop --level/--tolerance");
  if (args.local) throw ConfigError("--format tiles3d is always in ECEF: drop --local");
  std::vector<fs::path> tiles;
  for (const auto& t : m.tiles) tiles.push_back(fs::path(args.store) / t.file);
  std::vector<double> errors;
  for (const auto& l : m.levels) errors.push_back(l.tolerance);
  ExportOptions eo;
  eo.networks = split_names(args.networks);
  eo.ellipsoidal_heights = args.ellipsoidal;
  const Timer t;
  const Tiles3dStats s = export_tiles3d(tiles, eo, errors, args.output);
  std::cout << fmt::format("exported {} tiles x {} levels ({} glb, {:.1f} MB) to {} in {:.1f} s\n", s.tiles,
                           s.levels, s.contents, s.bytes / 1e6,
                           (fs::path(args.output) / "tileset.json").string(), t.seconds());
  return 0;
}

int cmd_export() {
  if (args.ellipsoidal && args.format != "glb" && args.format != "tiles3d")
    throw ConfigError("--ellipsoidal-heights applies to --format glb and tiles3d only");
  if (export_area_handles(args.format, args.area))
    return run_export_area(args.store, args.level, args.tolerance, args.format, args.output, args.networks,
                           args.area, args.local, args.ellipsoidal);
  const Manifest m = read_manifest(args.store);
  if (m.levels.empty()) throw RuntimeError(args.store + ": the manifest lists no levels");
  if (args.format == "tiles3d") return cmd_export_tiles3d(m);
  // What is left for here: a whole-store glb (AOI, CRS and the other formats went to
  // run_export_area), every tile streamed and welded on exact coordinates.
  if (args.local && args.format != "glb") throw ConfigError("--local applies to --format glb only");
  if (args.format != "glb")
    throw ConfigError(
        fmt::format("--format: '{}' is not supported (expected ply, obj, gpkg, glb, landxml, geotiff, "
                    "geojson or tiles3d)",
                    args.format));
  const int level = resolve_level(m, args.level, args.tolerance, false);
  std::vector<fs::path> tiles;
  for (const auto& t : m.tiles) tiles.push_back(fs::path(args.store) / t.file);
  ExportOptions eo;
  eo.level = static_cast<std::size_t>(level);
  eo.networks = split_names(args.networks);
  eo.ellipsoidal_heights = args.ellipsoidal;
  const fs::path out = args.output;
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  export_glb(tiles, eo, out, args.local ? GltfFrame::Kind::local : GltfFrame::Kind::ecef);
  std::cout << fmt::format("exported level {} (ε = {} m) to {}\n", level, m.levels[level].tolerance,
                           out.string());
  return 0;
}

}  // namespace

void register_commands(CLI::App& app) {
  auto* run = app.add_subcommand("run", "Run a job: build the store from a config");
  run->add_option("config", args.config, "job config (YAML)")->required();
  run->add_option("--threads", args.threads, "worker threads (default: job.threads)");
  run->add_flag("--dry-run", args.dry_run,
                "resolve the CRS and print the plan (tiles, borders, memory); write nothing");
  run->add_option("--shard", args.shard, "I/N: build the I-th of N shares of the tiles");
  run->add_flag("--finalize", args.finalize, "merge the shards' manifests into manifest.json");
  run->add_flag("--resume", args.resume,
                "keep the tiles and borders whose inputs and config are unchanged; rebuild the rest");
  run->add_option("--progress", args.progress, "auto, plain or none")
      ->check(CLI::IsMember({"auto", "plain", "none"}));

  auto* plan = app.add_subcommand("plan", "Tiles, borders and memory per tile of a job; no work");
  plan->add_option("config", args.config, "job config (YAML)")->required();
  plan->add_option("-o,--output", args.output, "also write the plan as JSON to this file");

  auto* validate = app.add_subcommand("validate", "Check a config and open every input; write nothing");
  validate->add_option("config", args.config, "job config (YAML)")->required();

  auto* info = app.add_subcommand("info", "Levels, tolerances, tiles, counts and max errors of a store");
  info->add_option("store", args.store, "store directory")->required();
  info->add_flag("--json", args.json, "print the manifest as JSON");

  auto* exp = app.add_subcommand("export", "Export a level of a store, or every level as 3D Tiles");
  exp->add_option("store", args.store, "store directory")->required();
  exp->add_option("--level", args.level, "level (0 = coarsest)");
  exp->add_option("--tolerance", args.tolerance, "coarsest level with certified ε ≤ this (m)");
  exp->add_option("--format", args.format,
                  "ply, obj, gpkg, glb (glTF binary, ECEF), landxml, geotiff, geojson (graphml with "
                  "--network-graph) or tiles3d (3D Tiles 1.1 of every level: -o is a directory; an existing "
                  "one is replaced only if empty or holding a tileset.json)")
      ->required();
  exp->add_flag("--local", args.local, "glb: coordinates in the working CRS instead of ECEF");
  exp->add_flag(
      "--ellipsoidal-heights", args.ellipsoidal,
      "glb, tiles3d: the store's heights are WGS84 ellipsoidal (default: EGM96 orthometric, converted)");
  exp->add_option("--networks", args.networks, "comma-separated network names (default: all)");
  exp->add_option("-o,--output", args.output, "output file (directory for tiles3d)")->required();
  add_export_area_options(*exp, args.area);
  register_qa(app);
  register_render(app);
}

int run_selected_command(CLI::App& app) {
  const auto* sub = app.get_subcommands().front();
  const std::string name = sub->get_name();
  if (name == "run") return cmd_run();
  if (name == "validate") return cmd_validate();
  if (name == "plan") return cmd_plan();
  if (name == "info") return cmd_info();
  if (name == "export") return cmd_export();
  if (name == "qa") return run_qa();
  if (name == "render") return run_render();
  throw ConfigError("unknown command " + name);
}

}  // namespace tnm
