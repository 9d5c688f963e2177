#pragma once
// inspect_store: every check of `tnm qa` over a store, one tile in memory at a time.
//
// What it reads: manifest.json (levels, tiles and their CRCs, tiling, borders, summary),
// each tiles/C_R.tnt once, borders/*.tnb, config.yaml (the rules that decide what a fault
// is: rivers.monotone, rivers.flow, levels.tolerances; defaults when absent) and, when
// present, qa/input.json (what the readers skipped; schema in store/README.md).
// Errors are measured against the finest level's vertices of each tile, which are the
// samples the certificate covers (the terrain samples that survived construction plus
// the network vertices); the inputs are not re-read, so a store can be checked where
// its inputs are not.
#include <filesystem>
#include <functional>
#include <string>

#include "model/tn_model.hpp"
#include "qa/qa_report.hpp"
#include "qa/tile_checks.hpp"

namespace tnm {

// Called with every tile that could be read, after its checks, while it is in memory.
using TileVisitor = std::function<void(const TNModel& model, const std::string& tile)>;

// Throws RuntimeError if the store has no readable manifest; everything else wrong in
// the store is a finding. keep_per_check caps the findings listed per check (counts are
// complete).
QaReport inspect_store(const std::filesystem::path& store, std::size_t keep_per_check = 200,
                       const TileVisitor& visit = {});

// The rules from STORE/config.yaml (defaults for a missing file or key).
QaRules read_qa_rules(const std::filesystem::path& store);

}  // namespace tnm
