#pragma once
// The plan of a job (DESIGN.md section 1, "plan"): the working CRS, the domain, the
// tiling scheme with its tiles, borders and corners, and an estimate of memory per
// tile. Computed without reading raster pixels; the same config gives the same plan.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/job_config.hpp"
#include "partition/border_key.hpp"
#include "partition/tiling_scheme.hpp"

namespace tnm {

struct TilePlan {
  TileKey key;
  Box2 box;                       // the tile rectangle (working CRS)
  std::uint64_t samples = 0;      // estimated terrain samples inside
  std::uint64_t memory = 0;       // estimated peak bytes while the tile is built
};

struct JobPlan {
  std::string wkt;                // working CRS
  std::string crs_name;
  std::vector<std::string> warnings;
  Box2 domain;                    // terrain extent, working CRS
  std::vector<Vec2> outline;      // terrain outline (networks are clipped to it)
  bool lattice = false;           // tile lines snapped to raster posts
  double post_spacing = 0;        // typical distance between samples (m)
  TilingScheme scheme;
  std::vector<TilePlan> tiles;    // canonical order (row-major from the south-west)
  std::vector<BorderKey> borders; // all_borders(scheme)
  std::uint64_t total_samples = 0;
  std::uint64_t memory_peak = 0;  // (threads + 1) tiles in flight plus the base
  int threads = 1;
};

// Bytes a tile needs per terrain sample while it is constructed and decimated, and the
// process's fixed base (GDAL, PROJ, code): measured with the bench (README numbers).
inline constexpr std::uint64_t kBytesPerSample = 600;
inline constexpr std::uint64_t kBaseBytes = 80ull << 20;

JobPlan make_plan(const JobConfig& cfg, int threads);
nlohmann::json plan_to_json(const JobPlan& plan);
// One screen: the scheme, a table of tiles (up to 40 rows, then a summary line).
std::string plan_table(const JobPlan& plan);

}  // namespace tnm
