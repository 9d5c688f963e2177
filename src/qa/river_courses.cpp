#include "qa/river_courses.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace tnm {

void RiverCourses::add_tile(const TNModel& m, const std::string& tile) {
  if (rules_.flow == "digitized" || m.levels.empty()) return;
  const auto& P = m.points;
  const Level& fin = m.finest();
  const std::size_t finest = m.levels.size() - 1;
  const std::vector<std::uint8_t> fixed_at = fixed_heights(m);
  for (std::uint32_t n = 0; n < m.networks.size(); ++n) {
    const CurveNetwork& net = m.networks[n];
    if (net.cls != NetworkClass::river) continue;
    const LinkChains& ch = fin.chains[n];
    const std::vector<std::uint8_t> reversed = river_links_reversed(m, n, finest, rules_);
    for (LinkId l = 0; l < ch.num_links(); ++l) {
      const auto c = ch.chain(l);
      if (c.size() < 2 || c.front() == c.back()) continue;
      LinkRecord rec;
      rec.tile = tile;
      rec.link = l;
      rec.a = {P[c.front()].x, P[c.front()].y, P[c.front()].z};
      rec.b = {P[c.back()].x, P[c.back()].y, P[c.back()].z};
      rec.tile_forward = !reversed[l];
      for (const bool forward : {true, false}) {
        Rise& r = forward ? rec.forward : rec.back;
        double last = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t k = 0; k < c.size(); ++k) {
          const VertexId v = forward ? c[k] : c[c.size() - 1 - k];
          const bool fixed = fixed_at[v] != 0;
          if (k > 0) {
            const VertexId u = forward ? c[k - 1] : c[c.size() - k];
            const double d = P[v].z - P[u].z;
            if (d > 0) {
              ++r.steps;
              if (d > r.value) {
                r.value = d;
                r.at = P[v];
                r.into_fixed = fixed;
                r.fixed_before = last;
              }
            }
          }
          if (fixed) last = P[v].z;
        }
        r.last_fixed = last;
      }
      features_[{net.name, net.links[l].feature}].push_back(rec);
    }
  }
}

void RiverCourses::finish(QaReport& r) const {
  QaHydrology& hy = r.hydrology;
  const QaSeverity sev = rules_.monotone == "fix" ? QaSeverity::fail : QaSeverity::warn;
  for (const auto& [key, links] : features_) {
    std::set<std::string> tiles;
    for (const LinkRecord& l : links) tiles.insert(l.tile);
    if (tiles.size() < 2) continue;  // one tile's check saw the whole river
    // Ends by exact position; a course is a connected set of links.
    using Pos = std::pair<double, double>;
    std::map<Pos, std::vector<std::size_t>> at;
    for (std::size_t i = 0; i < links.size(); ++i) {
      at[{links[i].a.x, links[i].a.y}].push_back(i);
      at[{links[i].b.x, links[i].b.y}].push_back(i);
    }
    std::vector<std::uint8_t> seen(links.size(), 0);
    for (std::size_t s = 0; s < links.size(); ++s) {
      if (seen[s]) continue;
      // The course through link s: its links and whether it is a simple path.
      std::vector<std::size_t> course, stack{s};
      seen[s] = 1;
      bool path = true;
      while (!stack.empty()) {
        const std::size_t i = stack.back();
        stack.pop_back();
        course.push_back(i);
        for (const LinkEnd& e : {links[i].a, links[i].b}) {
          const auto& there = at.at({e.x, e.y});
          path = path && there.size() <= 2;
          for (const std::size_t j : there)
            if (!seen[j]) {
              seen[j] = 1;
              stack.push_back(j);
            }
        }
      }
      if (!path || course.size() < 2) continue;
      // Its two ends (positions met once); start from the higher one.
      std::vector<std::pair<Pos, double>> ends;
      for (const std::size_t i : course)
        for (const LinkEnd& e : {links[i].a, links[i].b})
          if (at.at({e.x, e.y}).size() == 1) ends.push_back({{e.x, e.y}, e.z});
      if (ends.size() != 2 || ends[0].second == ends[1].second) continue;  // a ring, or no way down
      Pos here = ends[0].second > ends[1].second ? ends[0].first : ends[1].first;
      std::size_t prev = links.size();
      double ceiling = std::numeric_limits<double>::infinity();  // the last fixed height passed
      for (std::size_t step = 0; step < course.size(); ++step) {
        const auto& there = at.at(here);
        std::size_t i = links.size();
        for (const std::size_t j : there)
          if (j != prev) i = j;
        if (i == links.size()) break;
        const LinkRecord& l = links[i];
        const bool forward = Pos{l.a.x, l.a.y} == here;
        const Rise& rise = forward ? l.forward : l.back;
        // A rise into a fixed height above the last one before it: the construction's
        // reported rise (hydrology_checks.cpp, river_ceilings), a warning.
        const bool forced =
            rise.into_fixed && (std::isnan(rise.fixed_before) ? ceiling : rise.fixed_before) < rise.at.z;
        if (!std::isnan(rise.last_fixed)) ceiling = rise.last_fixed;
        if (rise.steps && forward != l.tile_forward) {
          const std::size_t finest = r.levels.empty() ? 0 : r.levels.size() - 1;
          if (hy.uphill_after.size() <= finest) hy.uphill_after.resize(finest + 1, 0);
          hy.uphill_after[finest] += rise.steps;
          ++hy.uphill_links;
          hy.uphill_max_rise = std::max(hy.uphill_max_rise, rise.value);
          r.findings.add(
              QaFinding::make(
                  "river_uphill", forced ? QaSeverity::warn : sev,
                  fmt::format("tile {}: river {} link {} (feature {}) runs uphill downstream of the whole "
                              "river (from its higher end, across tiles): {} step(s), the largest +{:.3f} m "
                              "to {:.3f} m at ({:.3f}, {:.3f}){}",
                              l.tile, key.first, l.link, key.second, rise.steps, rise.value, rise.at.z,
                              rise.at.x, rise.at.y,
                              forced
                                  ? " into a fixed height above a lower one upstream (lake or bridge water "
                                    "levels)"
                                  : ""))
                  .on_tile(l.tile)
                  .on_level(static_cast<int>(finest))
                  .on_link(key.first, l.link, key.second)
                  .at(rise.at.x, rise.at.y)
                  .with_value(rise.value));
        }
        here = forward ? Pos{l.b.x, l.b.y} : Pos{l.a.x, l.a.y};
        prev = i;
      }
    }
  }
}

}  // namespace tnm
