#pragma once
// RiverCourses: rivers downhill across tiles. Each tile's check (hydrology_checks.cpp)
// reads a river part of the tile from its higher end to its lower end; a river cut
// into pieces by tile borders may run the other way in one tile than the whole river
// does (a piece whose border end is its lower end while the river rises into that
// border from the tile before), and no tile sees the rise. With flow auto, this joins
// each river feature's finest-level links from every tile at their shared ends (exact
// x, y: border vertices are bit-identical), orients each course that is a simple path
// from its higher end to its lower end, as the pre-pass fixed it, and reports a rise in
// a link that its tile read the other way. Tiles are added one at a time; of each only
// a few numbers per river link are kept.
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "model/tn_model.hpp"
#include "qa/qa_report.hpp"
#include "qa/tile_checks.hpp"

namespace tnm {

class RiverCourses {
 public:
  explicit RiverCourses(QaRules rules) : rules_(std::move(rules)) {}
  void add_tile(const TNModel& model, const std::string& tile);
  void finish(QaReport& r) const;

 private:
  struct LinkEnd {
    double x, y, z;
  };
  struct Rise {  // the largest step up, reading the link one way
    double value = 0;
    std::uint64_t steps = 0;
    Vec3 at{};
    bool into_fixed = false;  // its upper vertex is a fixed height (lake level, bridge water)
    // The last fixed height before it in the link (NaN: none), and the link's last
    // one reading this way: what holds the vertex before the rise below (the ceiling
    // of hydrology_checks.cpp along the course).
    double fixed_before = std::numeric_limits<double>::quiet_NaN();
    double last_fixed = std::numeric_limits<double>::quiet_NaN();
  };
  struct LinkRecord {
    std::string tile;
    LinkId link = 0;
    LinkEnd a{}, b{};          // first and last chain vertex
    Rise forward, back;        // reading a -> b, and b -> a
    bool tile_forward = true;  // the tile's check read it a -> b
  };
  QaRules rules_;
  std::map<std::pair<std::string, std::int64_t>, std::vector<LinkRecord>> features_;  // (network, fid)
};

}  // namespace tnm
