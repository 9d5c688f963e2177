#pragma once
// run_job: the whole job as a script (DESIGN.md section 1): resolve the working CRS →
// read inputs → construct T_N → decimate T_{N-1}..T_0 → write the tile file → write
// the manifest → exports. Each phase is timed.
#include <filesystem>
#include <string>
#include <vector>

#include "config/job_config.hpp"

namespace tnm {

struct RunOptions {
  int threads = -1;          // -1: take job.threads from the config
  bool dry_run = false;      // resolve and check everything, write nothing
};

struct StageTime {
  std::string stage;
  double seconds = 0;
  std::size_t peak_rss = 0;  // process peak RSS after the stage (bytes)
};

struct LevelSummary {
  int level = 0;
  double tolerance = 0, max_error = 0, rmse = 0;
  std::size_t vertices = 0, triangles = 0, link_vertices = 0;
};

struct RunSummary {
  std::filesystem::path store;
  std::string crs_name;
  std::size_t samples = 0, cells = 0, nodes = 0, links = 0, bridges = 0;
  std::vector<LevelSummary> levels;
  std::vector<StageTime> stages;
  std::vector<std::filesystem::path> exports;
  std::vector<std::string> warnings;
  std::size_t border_rounds = 0;  // tiled: extra tile rounds for border vetoes (docs/tiling.md)
  std::size_t border_vetoes = 0;  // tiled: border points kept because a tile vetoed their removal
};

// The working CRS of a job as WKT: `crs:` resolved, or for `crs: auto` the input's
// own projected/local CRS, or the UTM/UPS zone of the domain centre for geographic
// input (a warning is appended when the domain is wider than the zone).
std::string working_crs(const JobConfig& cfg, std::vector<std::string>* warnings);

RunSummary run_job(const JobConfig& cfg, const RunOptions& opt);

// Checks the config's inputs (CRS, files, layers, geometry types) without writing.
// Returns warnings; throws the first error.
std::vector<std::string> validate_job(const JobConfig& cfg);

}  // namespace tnm
