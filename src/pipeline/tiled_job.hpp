#pragma once
// The tiled job (DESIGN.md sections 1 and 6): plan → network pre-pass → cut at grid
// lines → corners and borders (parallel) → tiles through a bounded TBB pipeline →
// finalize. Every tile is a pure function of (config, tile key, inputs, border files),
// so the output is the same for any thread count, tile order or shard split.
#include "core/progress.hpp"
#include "partition/shard.hpp"
#include "pipeline/job_plan.hpp"
#include "pipeline/run_job.hpp"
#include "store/manifest.hpp"

namespace tnm {

struct TiledOptions {
  int threads = 1;                 // worker threads (>= 1)
  ShardSpec shard;                 // which share of the tiles to build
  bool finalize_only = false;      // only merge shard manifests into manifest.json
  Progress progress;               // called after each tile: share of the tiles done, "tiles i/n, cells/s"
};

RunSummary run_tiled_job(const JobConfig& cfg, const JobPlan& plan, const TiledOptions& opt);

// Writes manifest.json from the tile files listed (recomputing every figure from them)
// and the network pre-pass summary. Used by a whole run and by --finalize.
void finalize_store(const JobConfig& cfg, const JobPlan& plan, std::vector<ManifestTile> entries,
                    const nlohmann::json& prepass, RunSummary* sum);
// Merges manifest.shard-I-of-N.json of every shard into manifest.json.
RunSummary finalize_shards(const JobConfig& cfg, const JobPlan& plan);

}  // namespace tnm
