#pragma once
// The tiled job (DESIGN.md sections 1 and 6): plan → network pre-pass → cut at grid
// lines → corners and borders (parallel) → tiles through a bounded TBB pipeline →
// finalize. Every tile is a pure function of (config, tile key, inputs, border files),
// so the output is the same for any thread count, tile order or shard split.
#include "core/progress.hpp"
#include "partition/shard.hpp"
#include "pipeline/input_report.hpp"
#include "pipeline/job_plan.hpp"
#include "pipeline/run_job.hpp"
#include "store/manifest.hpp"

namespace tnm {

struct TiledOptions {
  int threads = 1;                 // worker threads (>= 1)
  ShardSpec shard;                 // which share of the tiles to build
  bool finalize_only = false;      // only merge shard manifests into manifest.json
  bool resume = false;             // reuse tiles and borders whose inputs are unchanged (resume.hpp)
  Progress progress;               // called after each tile: share of the tiles done, "tiles i/n, cells/s"
};

RunSummary run_tiled_job(const JobConfig& cfg, const JobPlan& plan, const TiledOptions& opt);

// Writes manifest.json from the tile files listed (summing the figures of their HEAD
// sections: counts, and each level's triangles, max error and rmse as the decimator
// measured them) and the network pre-pass summary, and qa/input.json; then removes what
// the manifest does not account for (tiles, borders and tile records outside the plan,
// a killed run's temporary files). Used by a whole run and by --finalize. Each tile's
// size must be its entry's; with check_crc (tiles written by other processes: shards)
// its whole-file CRC too.
void finalize_store(const JobConfig& cfg, const JobPlan& plan, std::vector<ManifestTile> entries,
                    const nlohmann::json& prepass, const InputReport& qa, RunSummary* sum, bool check_crc);
// Merges manifest.shard-I-of-N.json of every shard into manifest.json.
RunSummary finalize_shards(const JobConfig& cfg, const JobPlan& plan);

}  // namespace tnm
