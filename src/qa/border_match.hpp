#pragma once
// BorderMatch: whether the two tiles of every border share its vertices exactly, at
// every level (the watertightness of a tiled store, DESIGN.md s. 1). Tiles are added one
// at a time; of each only the vertices on its four border lines are kept (sorted along
// the line, per level), so memory grows with the borders' length, never with the tiles.
// finish() then compares the two sides of each border vertex for vertex (x, y and z
// bit-identical, as export/merge_level.hpp welds them) and each side, level by level,
// with the border file (borders/<name>.tnb): level k holds exactly its points with
// min_level <= k.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "model/tn_model.hpp"
#include "qa/qa_report.hpp"
#include "store/manifest.hpp"

namespace tnm {

class BorderMatch {
 public:
  BorderMatch(const ManifestTiling& tiling, std::vector<ManifestBorder> borders);

  // The vertices of each level of tile (col, row) on its four border lines.
  void add_tile(const TNModel& model, int col, int row);

  // Compares, reads the border files under `store` (a missing or unreadable one is a
  // border_file finding) and fills r.borders and the border findings.
  void finish(const std::filesystem::path& store, QaReport& r) const;

 private:
  struct Side {
    std::string tile;
    std::vector<std::vector<Vec3>> levels;  // per level, sorted along the border
  };
  struct Entry {
    Side side[2];  // 0: west or south tile, 1: east or north tile
    bool has[2] = {false, false};
  };
  ManifestTiling tiling_;
  std::vector<ManifestBorder> borders_;
  std::map<std::string, Entry> entries_;  // by border name
};

}  // namespace tnm
