#include "io/self_intersection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "model/predicates.hpp"

namespace tnm::io_detail {
namespace {

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }

bool on_segment(Vec2 p, Vec2 a, Vec2 b) {
  return orient2d(a, b, p) == 0 && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) &&
         std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
}

// A point shared by two intersecting segments (for the message only).
Vec2 meeting_point(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double den = cross(sub(b, a), sub(d, c));
  if (den != 0) {
    const double t = std::clamp(cross(sub(c, a), sub(d, c)) / den, 0.0, 1.0);
    return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
  }
  for (Vec2 p : {c, d})
    if (on_segment(p, a, b)) return p;
  for (Vec2 p : {a, b})
    if (on_segment(p, c, d)) return p;
  return a;
}

}  // namespace

std::optional<Vec2> find_self_intersection(std::span<const Vec3> points, bool closed) {
  const std::size_t n = points.size();
  if (n < 2) return std::nullopt;
  const std::size_t m = closed ? n : n - 1;  // segment i runs from point i to point i+1 (mod n)
  if (closed && n < 3) return points[0].xy();
  const auto a_of = [&](std::size_t i) { return points[i].xy(); };
  const auto b_of = [&](std::size_t i) { return points[(i + 1) % n].xy(); };

  std::optional<std::pair<std::size_t, std::size_t>> best;
  const auto consider = [&](std::size_t i, std::size_t j) {  // i < j
    if (best && std::pair(i, j) >= *best) return;
    const bool adjacent = j == i + 1 || (closed && i == 0 && j == m - 1);
    if (adjacent) {
      // They share one vertex v; they meet elsewhere only if collinear and folding back.
      Vec2 u, v, w;
      if (j == i + 1) {
        u = a_of(i);
        v = b_of(i);
        w = b_of(j);
      } else {
        u = b_of(0);
        v = a_of(0);
        w = a_of(m - 1);
      }
      if (m == 2 && closed) return;  // handled by n < 3
      if (orient2d(u, v, w) == 0 && dot(sub(v, u), sub(w, v)) < 0) best = std::pair(i, j);
      return;
    }
    if (segments_intersect(a_of(i), b_of(i), a_of(j), b_of(j))) best = std::pair(i, j);
  };

  if (m <= 64) {  // small chains: all pairs
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = i + 1; j < m; ++j) consider(i, j);
  } else {
    Box2 box;
    for (const Vec3& p : points) box.expand(p.x, p.y);
    const double w = std::max(box.width(), 1e-300), h = std::max(box.height(), 1e-300);
    const double cell = std::max(std::sqrt(w * h / static_cast<double>(m)), std::max(w, h) / 4096.0);
    const int cols = std::clamp(static_cast<int>(w / cell) + 1, 1, 4096);
    const int rows = std::clamp(static_cast<int>(h / cell) + 1, 1, 4096);
    const double sx = cols / w, sy = rows / h;
    const auto cx = [&](double x) { return std::clamp(static_cast<int>((x - box.min_x) * sx), 0, cols - 1); };
    const auto cy = [&](double y) { return std::clamp(static_cast<int>((y - box.min_y) * sy), 0, rows - 1); };
    struct Range {
      int c0, c1, r0, r1;
    };
    std::vector<Range> range(m);
    std::vector<std::uint32_t> count(static_cast<std::size_t>(cols) * rows + 1, 0);
    for (std::size_t i = 0; i < m; ++i) {
      const Vec2 a = a_of(i), b = b_of(i);
      range[i] = {cx(std::min(a.x, b.x)), cx(std::max(a.x, b.x)), cy(std::min(a.y, b.y)),
                  cy(std::max(a.y, b.y))};
      for (int r = range[i].r0; r <= range[i].r1; ++r)
        for (int c = range[i].c0; c <= range[i].c1; ++c) ++count[static_cast<std::size_t>(r) * cols + c + 1];
    }
    for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
    std::vector<std::uint32_t> items(count.back());
    std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < m; ++i)  // increasing i: each cell's list is sorted
      for (int r = range[i].r0; r <= range[i].r1; ++r)
        for (int c = range[i].c0; c <= range[i].c1; ++c)
          items[fill[static_cast<std::size_t>(r) * cols + c]++] = static_cast<std::uint32_t>(i);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const std::size_t cell_id = static_cast<std::size_t>(r) * cols + c;
        const std::uint32_t lo = count[cell_id], hi = count[cell_id + 1];
        for (std::uint32_t x = lo; x < hi; ++x) {
          const std::size_t i = items[x];
          for (std::uint32_t y = x + 1; y < hi; ++y) {
            const std::size_t j = items[y];
            // Test each pair once: in the first cell (row-major) both ranges share.
            const int fc = std::max(range[i].c0, range[j].c0), fr = std::max(range[i].r0, range[j].r0);
            if (fc != c || fr != r) continue;
            consider(i, j);
          }
        }
      }
    }
  }
  if (!best) return std::nullopt;
  const auto [i, j] = *best;
  if (j == i + 1) return b_of(i);
  if (closed && i == 0 && j == m - 1) return a_of(0);
  return meeting_point(a_of(i), b_of(i), a_of(j), b_of(j));
}

}  // namespace tnm::io_detail
