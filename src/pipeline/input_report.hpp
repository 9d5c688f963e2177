#pragma once
// What a job skipped of its input (DESIGN.md section 7, rules.on_bad_sample and
// rules.on_bad_feature: skip): STORE/qa/input.json, read by `tnm qa`. Schema:
//   {"samples": {"read": N, "skipped": [{"input": path, "reason": str, "count": N,
//                                        "first": {"x": .., "y": .., "tile": "C_R"}}]},
//    "features": [{"network": str, "layer": str, "feature": fid, "reason": str,
//                  "x": .., "y": ..}]}
// x, y are working-CRS coordinates (null when the item has no position). "read" counts
// every terrain sample positioned in the domain once (nodata posts excluded), kept or
// skipped; a sample on a tile line is counted in the tile that owns it (half-open rule).
// Sample groups are in the order of their first sample (tiles in canonical order, then
// reading order), features in network, fid order, so the file is deterministic.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "partition/tile_key.hpp"

namespace tnm {

struct SkippedSampleGroup {
  std::string input;   // terrain input path
  std::string reason;  // "invalid height (NaN or infinite)", ...
  std::uint64_t count = 0;
  std::optional<Vec2> first;    // position of the first one (none: it has no position)
  std::optional<TileKey> tile;  // the tile that owns the first one
};

struct SkippedFeatureItem {
  std::string network, layer;
  std::int64_t feature = -1;  // OGR fid
  std::string reason;
  std::optional<Vec2> at;  // where the fault is (working CRS), if known
};

struct InputReport {
  std::uint64_t samples_read = 0;
  std::vector<SkippedSampleGroup> samples_skipped;
  std::vector<SkippedFeatureItem> features;

  // One skipped sample: counted in its (input, reason) group, the first kept.
  void skip_sample(const std::string& input, const std::string& reason, std::optional<Vec2> at,
                   std::optional<TileKey> tile, std::uint64_t count = 1);
  // Adds the samples of `other` (features are not merged: every pass sees the same
  // features). A group's first sample is the one of the earlier tile (canonical order).
  void merge_samples(const InputReport& other);
  std::uint64_t skipped_count() const;
};

nlohmann::json to_json(const InputReport& r);
InputReport input_report_from_json(const nlohmann::json& j);
// Writes STORE/qa/input.json atomically.
void write_input_report(const std::filesystem::path& store, const InputReport& r);

}  // namespace tnm
