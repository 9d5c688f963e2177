#include "partition/border_profile.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace tnm {
namespace {

// Max vertical distance of vertices (a, b) exclusive to the chord a-b.
double chord_error(std::span<const double> s, std::span<const double> z, std::size_t a, std::size_t b) {
  double e = 0;
  const double ds = s[b] - s[a];
  for (std::size_t i = a + 1; i < b; ++i) {
    const double t = ds != 0 ? (s[i] - s[a]) / ds : 0.0;
    e = std::max(e, std::abs(z[i] - (z[a] + t * (z[b] - z[a]))));
  }
  return e;
}

}  // namespace

std::vector<std::uint8_t> decimate_profile(std::span<const double> s, std::span<const double> z,
                                           std::span<const std::uint8_t> locked,
                                           std::span<const double> tolerances, double max_first_chord,
                                           std::span<const NearSample> near, double sliver) {
  const std::size_t n = s.size();
  const auto levels = static_cast<std::uint8_t>(tolerances.size());
  std::vector<std::uint8_t> min_level(n, levels);
  if (n == 0) return min_level;
  std::vector<std::size_t> prev(n), next(n);
  std::vector<char> alive(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    prev[i] = i == 0 ? n : i - 1;
    next[i] = i + 1;
  }
  double max_chord = max_first_chord;
  bool first = true;
  // Whether no near sample lies under the chord a-b within sliver * its length.
  const auto clear = [&](std::size_t a, std::size_t b) {
    if (!first || near.empty() || sliver <= 0) return true;
    const double limit = sliver * (s[b] - s[a]);
    auto it = std::upper_bound(near.begin(), near.end(), s[a],
                               [](double v, const NearSample& w) { return v < w.s; });
    for (; it != near.end() && it->s < s[b]; ++it)
      if (it->d < limit) return false;
    return true;
  };
  auto removable = [&](std::size_t i) {
    return !locked[i] && prev[i] != n && next[i] < n && s[next[i]] - s[prev[i]] <= max_chord &&
           clear(prev[i], next[i]);
  };
  using Item = std::pair<double, std::size_t>;  // (error, index): min-heap, ties by index
  for (std::size_t k = 0; k < tolerances.size(); ++k) {
    const double eps = tolerances[k];
    if (k > 0) {
      max_chord = std::numeric_limits<double>::infinity();
      first = false;
    }
    const auto level = static_cast<std::uint8_t>(levels - 1 - k);  // level this pass builds
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    std::vector<double> cost(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (alive[i] && removable(i)) {
        cost[i] = chord_error(s, z, prev[i], next[i]);
        heap.push({cost[i], i});
      }
    while (!heap.empty()) {
      const auto [c, i] = heap.top();
      heap.pop();
      if (!alive[i] || c != cost[i] || !removable(i)) continue;  // stale entry
      if (c > eps) break;
      alive[i] = 0;
      min_level[i] = static_cast<std::uint8_t>(level + 1);  // last level that has it
      const std::size_t p = prev[i], q = next[i];
      next[p] = q;
      prev[q] = p;
      for (std::size_t j : {p, q})
        if (removable(j)) {
          cost[j] = chord_error(s, z, prev[j], next[j]);
          heap.push({cost[j], j});
        }
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (alive[i]) min_level[i] = 0;
  return min_level;
}

}  // namespace tnm
