#pragma once
// Geometry helpers of the AOI clip tests: point location on a surface, polygon areas
// and distances, computed independently of the code under test (plain doubles).
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "core/geometry.hpp"
#include "export/level_surface.hpp"

namespace tnm::test {

inline double tri_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

inline double surface_area(const LevelSurface& s) {
  double a = 0;
  for (const auto& t : s.triangles) a += tri_area(s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]);
  return a;
}

inline double ring_area(const std::vector<Vec2>& r) {
  double a = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Vec2 p = r[i], q = r[(i + 1) % r.size()];
    a += (p.x - r[0].x) * (q.y - r[0].y) - (q.x - r[0].x) * (p.y - r[0].y);
  }
  return 0.5 * a;
}

// Sutherland-Hodgman of any simple ring against a box (convex): the area of the result
// is the area of ring ∩ box.
inline std::vector<Vec2> clip_ring_to_box(std::vector<Vec2> poly, const Box2& b) {
  const auto clip = [&](auto inside, auto cross) {
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2 p = poly[i], q = poly[(i + 1) % poly.size()];
      const bool ip = inside(p), iq = inside(q);
      if (ip) out.push_back(p);
      if (ip != iq) out.push_back(cross(p, q));
    }
    poly = std::move(out);
  };
  const auto at_x = [](Vec2 p, Vec2 q, double x) {
    return Vec2{x, p.y + (x - p.x) / (q.x - p.x) * (q.y - p.y)};
  };
  const auto at_y = [](Vec2 p, Vec2 q, double y) {
    return Vec2{p.x + (y - p.y) / (q.y - p.y) * (q.x - p.x), y};
  };
  clip([&](Vec2 p) { return p.x >= b.min_x; }, [&](Vec2 p, Vec2 q) { return at_x(p, q, b.min_x); });
  clip([&](Vec2 p) { return p.x <= b.max_x; }, [&](Vec2 p, Vec2 q) { return at_x(p, q, b.max_x); });
  clip([&](Vec2 p) { return p.y >= b.min_y; }, [&](Vec2 p, Vec2 q) { return at_y(p, q, b.min_y); });
  clip([&](Vec2 p) { return p.y <= b.max_y; }, [&](Vec2 p, Vec2 q) { return at_y(p, q, b.max_y); });
  return poly;
}

inline double segment_distance(Vec2 p, Vec2 a, Vec2 b) { return std::sqrt(distance2_point_segment(p, a, b)); }

inline double ring_distance(Vec2 p, const std::vector<Vec2>& r) {
  double d = INFINITY;
  for (std::size_t i = 0; i < r.size(); ++i)
    d = std::min(d, segment_distance(p, r[i], r[(i + 1) % r.size()]));
  return d;
}

inline bool in_ring(Vec2 p, const std::vector<Vec2>& r) {  // even-odd
  bool in = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
    if ((r[i].y > p.y) != (r[j].y > p.y) &&
        p.x < (r[j].x - r[i].x) * (p.y - r[i].y) / (r[j].y - r[i].y) + r[i].x)
      in = !in;
  return in;
}

// Point location over a surface's triangles (bucket grid); z on the plane of a triangle
// holding p within `slack` (barycentric), or nullopt.
class Locator {
 public:
  explicit Locator(const LevelSurface& s, int side = 64) : s_(s), side_(side) {
    for (const Vec3& v : s.vertices) box_.expand(v.x, v.y);
    cells_.resize(static_cast<std::size_t>(side) * side);
    for (std::uint32_t t = 0; t < s.triangles.size(); ++t) {
      Box2 b;
      for (std::uint32_t v : s.triangles[t]) b.expand(s.vertices[v].x, s.vertices[v].y);
      for (int r = row(b.min_y); r <= row(b.max_y); ++r)
        for (int c = col(b.min_x); c <= col(b.max_x); ++c) cells_[r * side_ + c].push_back(t);
    }
  }
  std::optional<double> z(Vec2 p, double slack = 1e-9) const {
    if (!box_.inflated(1e-6).contains(p.x, p.y)) return std::nullopt;
    for (std::uint32_t t : cells_[row(p.y) * side_ + col(p.x)]) {
      const Vec3 &a = s_.vertices[s_.triangles[t][0]], &b = s_.vertices[s_.triangles[t][1]],
                 &c = s_.vertices[s_.triangles[t][2]];
      const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
      if (det <= 0) continue;
      const double u = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / det;
      const double v = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
      if (u >= -slack && v >= -slack && u + v <= 1 + slack) return a.z + u * (b.z - a.z) + v * (c.z - a.z);
    }
    return std::nullopt;
  }

 private:
  int col(double x) const {
    return std::clamp(static_cast<int>((x - box_.min_x) / std::max(box_.width(), 1e-300) * side_), 0,
                      side_ - 1);
  }
  int row(double y) const {
    return std::clamp(static_cast<int>((y - box_.min_y) / std::max(box_.height(), 1e-300) * side_), 0,
                      side_ - 1);
  }
  const LevelSurface& s_;
  int side_;
  Box2 box_;
  std::vector<std::vector<std::uint32_t>> cells_;
};

}  // namespace tnm::test
