#pragma once
// A small synthetic job for the QA tests, run through the real tiled pipeline: a 121 x 61
// post DEM (10 m, EPSG:32633) with a valley, a river down the valley crossing the tile
// border, a lake and a road crossing the river; 2 x 1 tiles, 4 levels. Plus helpers to
// tamper with a store's tiles (the faults the pipeline itself never writes).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "model/tn_model.hpp"

namespace tnm::test {

inline constexpr double kX0 = 500000, kY0 = 5000000;  // south-west corner of the DEM

struct SyntheticJob {
  std::filesystem::path store;
  std::vector<Vec2> river, road, lake;  // the input geometries (lake: closed ring)
  Vec2 crossing;                        // where the road crosses the river
};

// Writes the inputs and config into dir and runs the job (bridges: [[road, river]] or
// none). Returns the store (dir/store).
SyntheticJob build_synthetic_job(const std::filesystem::path& dir, bool bridge_rule);

// Reads tile `name` ("0_0"), lets edit change it, writes it back and updates the tile's
// CRC and size in manifest.json, so the store is consistent except for the edit.
void rewrite_tile(const std::filesystem::path& store, const std::string& name,
                  const std::function<void(TNModel&)>& edit);

// A fresh directory under the system temp dir, removed with everything in it (kept when
// TNM_KEEP_TEST_DIRS is set).
class QaTempDir {
 public:
  explicit QaTempDir(const std::string& tag);
  ~QaTempDir();
  QaTempDir(const QaTempDir&) = delete;
  QaTempDir& operator=(const QaTempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace tnm::test
